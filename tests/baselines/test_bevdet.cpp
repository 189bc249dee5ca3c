// The BEVDet4D-style baseline: frustum rays against the core camera model, LSS pooling against
// hand-computed sums, the lift putting a one-hot depth where the geometry says, shapes, gradient
// flow, config errors and overfitting two frames.
#include <gtest/gtest.h>

#include <algorithm>

#include "baselines/baselines.h"
#include "baselines/bevdet.h"
#include "common/test_util.h"
#include "core/config.h"
#include "core/error.h"
#include "models/depth_supervision.h"
#include "models/losses.h"
#include "models/test_util.h"

namespace hocc::baselines {
namespace {

using models::FrameBatch;
using models::ModelContext;

std::string tiny_yaml(const std::string& extra = "", int past = 1) {
  return "model: bevdet\nseed: 3\nnetwork:\n  past_frames: " + std::to_string(past) +
         "\n  image_size: [64, 48]\n  output_stride: 2\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  depth: {min_m: 0.1, max_m: 2.5, bins: 12}\n  context_channels: 8\n"
         "  bev_encoder: {channels: [8, 16, 16], blocks: [1, 1, 1], neck_mid: 16, out_channels: 16}\n"
         "  head: {height_channels: 4, blocks3d: 1}\n" +
         extra;
}

std::shared_ptr<models::OccupancyModel> tiny_model(const std::string& extra = "", int past = 1) {
  register_baselines();
  return models::create_model(ConfigNode::parse(tiny_yaml(extra, past), "bevdet.yaml"),
                              models::testing::tiny_context());
}

// B frames of a ring of 3 cameras with `points` LiDAR points each (synthetic_batch on tiny_context()).
FrameBatch ring_batch(const models::OccupancyModel& m, int64_t B, int64_t points, uint64_t seed) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(3, 320, 240, &cams, &T);
  return models::synthetic_batch(m, models::testing::tiny_context(), cams, T, B, points, seed);
}

TEST(BevDetFrustum, RaysProjectBackToTheirFullResolutionPixel) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(3, 320, 240, &cams, &T);  // rational, Kannala-Brandt, pinhole
  const int64_t W = 64, H = 48, fW = 8, fH = 6;
  for (auto mode : {models::ProjectionMode::kDistortionAware, models::ProjectionMode::kPinhole}) {
    Frustum f = frustum_rays(cams, torch::Tensor(), 1, W, H, fW, fH, mode);
    ASSERT_EQ(f.rays.sizes(), (std::vector<int64_t>{1, 3, fW * fH, 3}));
    for (int n = 0; n < 3; ++n) {
      const CameraModel& c = cams[size_t(n)];
      CameraModel pin = c;
      pin.type = CameraModel::Type::kPinhole;
      pin.dist.fill(0);
      const CameraModel& model = mode == models::ProjectionMode::kPinhole ? pin : c;
      int checked = 0;
      for (int64_t i = 0; i < fH; ++i)
        for (int64_t j = 0; j < fW; ++j) {
          const int64_t p = i * fW + j;
          if (!f.valid[0][n][p].item<bool>()) continue;
          // linspace over the input image, then the resize back: u = (u_in + 0.5) / s - 0.5.
          const double u_in = double(j) * (W - 1) / (fW - 1), v_in = double(i) * (H - 1) / (fH - 1);
          const Eigen::Vector2d want((u_in + 0.5) * c.width / W - 0.5, (v_in + 0.5) * c.height / H - 0.5);
          Eigen::Vector3d ray(f.rays[0][n][p][0].item<double>(), f.rays[0][n][p][1].item<double>(),
                              f.rays[0][n][p][2].item<double>());
          EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
          Eigen::Vector2d uv;
          ASSERT_TRUE(model.project(ray, &uv, false)) << n << " " << p;
          EXPECT_NEAR(uv.x(), want.x(), 1e-6) << "camera " << n << " pixel " << p;
          EXPECT_NEAR(uv.y(), want.y(), 1e-6) << "camera " << n << " pixel " << p;
          ++checked;
        }
      EXPECT_GT(checked, fW * fH / 2) << "camera " << n;
    }
  }
}

TEST(BevDetPool, SumsDepthTimesContextPerCellAndDropsOutsiders) {
  // B = 1, N = 1, D = 2, one row of P = 2 pixels, C = 2; a 2 x 2 BEV of 1 m cells from (0, 0).
  models::BevGrid bev{0.0, 0.0, 1.0, 2, 2};
  torch::Tensor depth = torch::tensor({0.25f, 0.5f, 0.75f, 0.5f}).view({1, 2, 1, 2});  // [BN, D, fH, fW]
  torch::Tensor ctx = torch::tensor({1.f, 2.f, 10.f, 20.f}).view({1, 2, 1, 2});        // [BN, C, fH, fW]
  torch::Tensor pts = torch::zeros({1, 1, 2, 2, 3}, torch::kDouble);                   // [B, N, D, P, 3]
  auto set = [&](int d, int p, double x, double y, double z) {
    pts[0][0][d][p][0] = x;
    pts[0][0][d][p][1] = y;
    pts[0][0][d][p][2] = z;
  };
  set(0, 0, 0.5, 0.5, 0.0);  // cell (0, 0): depth 0.25 x ctx (1, 10)
  set(1, 0, 1.5, 0.5, 0.0);  // cell (1, 0): depth 0.75 x ctx (1, 10)
  set(0, 1, 0.2, 0.9, 0.0);  // cell (0, 0): depth 0.5 x ctx (2, 20)
  set(1, 1, 1.5, 1.5, 5.0);  // above the z range: dropped
  torch::Tensor valid = torch::ones({1, 1, 2}, torch::kBool);
  torch::Tensor out = lss_pool(depth, ctx, pts, valid, bev, -1.0, 1.0);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{1, 2, 2, 2}));
  EXPECT_FLOAT_EQ(out[0][0][0][0].item<float>(), 0.25f * 1 + 0.5f * 2);
  EXPECT_FLOAT_EQ(out[0][1][0][0].item<float>(), 0.25f * 10 + 0.5f * 20);
  EXPECT_FLOAT_EQ(out[0][0][1][0].item<float>(), 0.75f * 1);
  EXPECT_FLOAT_EQ(out[0][1][1][0].item<float>(), 0.75f * 10);
  EXPECT_FLOAT_EQ(out[0][0][1][1].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(out[0][0][0][1].item<float>(), 0.0f);
  // An invalid pixel contributes nothing.
  valid[0][0][1] = false;
  EXPECT_FLOAT_EQ(lss_pool(depth, ctx, pts, valid, bev, -1.0, 1.0)[0][0][0][0].item<float>(), 0.25f);
  // Gradients: d out(0,0,c0) / d depth(d0,p0) = ctx(c0, p0) = 1.
  torch::Tensor dg = depth.clone().requires_grad_(true);
  lss_pool(dg, ctx, pts, torch::ones({1, 1, 2}, torch::kBool), bev, -1.0, 1.0)[0][0][0][0].backward();
  EXPECT_FLOAT_EQ(dg.grad()[0][0][0][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(dg.grad()[0][1][0][0].item<float>(), 0.0f);
}

TEST(BevDetLift, APixelsRayAtEachBinLandsWhereTheCameraModelSays) {
  // One Kannala-Brandt camera of the ring, yawed 60 degrees, lifted at 3 distances; every lifted
  // point must project back to its pixel and lie at its bin's distance from the camera centre.
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(6, 320, 240, &cams, &T);
  const CameraModel cam = cams[1];
  const Transform Tc = T[1];
  Frustum f = frustum_rays({cam}, torch::Tensor(), 1, 64, 48, 8, 6, models::ProjectionMode::kDistortionAware);
  torch::Tensor Tt = torch::zeros({1, 1, 4, 4}, torch::kDouble);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) Tt[0][0][i][j] = Tc.matrix()(i, j);
  torch::Tensor bins = torch::tensor({0.5, 1.0, 2.0}, torch::kDouble);
  torch::Tensor pts = lift_points(f.rays, Tt, bins, torch::Tensor());
  ASSERT_EQ(pts.sizes(), (std::vector<int64_t>{1, 1, 3, 48, 3}));
  for (int64_t p = 0; p < 48; p += 7) {
    if (!f.valid[0][0][p].item<bool>()) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d P(pts[0][0][k][p][0].item<double>(), pts[0][0][k][p][1].item<double>(),
                              pts[0][0][k][p][2].item<double>());
      const Eigen::Vector3d pc = Tc.inverse() * P;
      EXPECT_NEAR(pc.norm(), bins[k].item<double>(), 1e-9);
      Eigen::Vector2d uv, uv0;
      ASSERT_TRUE(cam.project(pc, &uv, false));
      const Eigen::Vector3d r0(f.rays[0][0][p][0].item<double>(), f.rays[0][0][p][1].item<double>(),
                               f.rays[0][0][p][2].item<double>());
      ASSERT_TRUE(cam.project(r0, &uv0, false));
      EXPECT_NEAR((uv - uv0).norm(), 0.0, 1e-6);
    }
  }
  // A BEV augmentation (a shift by +1 m in x) moves every point by it.
  torch::Tensor aug = torch::eye(4, torch::kDouble).unsqueeze(0);
  aug[0][0][3] = 1.0;
  torch::Tensor moved = lift_points(f.rays, Tt, bins, aug);
  EXPECT_NEAR((moved.select(4, 0) - pts.select(4, 0) - 1.0).abs().max().item<double>(), 0.0, 1e-12);
  EXPECT_NEAR((moved.select(4, 1) - pts.select(4, 1)).abs().max().item<double>(), 0.0, 1e-12);
}

TEST(BevDet, ForwardShapesGradientFlowAndHistory) {
  auto m = tiny_model();
  FrameBatch b = ring_batch(*m, 2, 10, 5);
  b.points.clear();  // camera-only: no LiDAR needed
  auto out = m->forward(b);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 4, 16, 16, 4}));
  out.logits.sum().backward();
  for (const auto& kv : m->named_parameters()) {
    if (kv.key().rfind("depth_net", 0) == 0 || kv.key().rfind("image_backbone.stem", 0) == 0) {
      ASSERT_TRUE(kv.value().grad().defined()) << kv.key();
      EXPECT_GT(kv.value().grad().abs().sum().item<double>(), 0) << kv.key();
    }
  }
  EXPECT_EQ(m->name(), "bevdet");
  EXPECT_EQ(m->output_stride(), 2);
  EXPECT_EQ(m->blocks().front(), "image_backbone");
}

TEST(BevDet, ConfigErrorsNameTheKey) {
  register_baselines();
  auto expect_error = [](const std::string& yaml, const std::string& needle) {
    models::testing::expect_config_error(yaml, needle, models::testing::tiny_context());
  };
  expect_error(tiny_yaml("  modality: lidar\n"), "network.modality");
  expect_error(tiny_yaml("", 4), "network.past_frames");
  std::string y = tiny_yaml();
  expect_error(y.replace(y.find("min_m: 0.1"), 10, "min_m: 9.0"), "network.depth");
  expect_error(tiny_yaml("  projection: fisheye\n"), "network.projection");
  y = tiny_yaml();
  expect_error(y.replace(y.find("bins: 12"), 8, "bins: 12, loss_weight: -1"), "network.depth.loss_weight");
  expect_error(tiny_yaml("  depth_net: {type: dcn}\n"), "network.depth_net.type");
  expect_error(tiny_yaml("  depth_net: {mid_channels: 8}\n"), "mid_channels");  // type conv has no other key
  expect_error(tiny_yaml("  depth_net: {type: cm}\n  depth_encoder: {channels: 8, convs: 1}\n"),
               "network.depth_encoder");
  expect_error(tiny_yaml("  depth_net: {type: cm, aspp: false, aspp_mid_channels: 8}\n"),
               "network.depth_net.aspp_mid_channels");
}

// depth_net type conv (the default) is the plain 1x1 conv, named as before; type cm puts the
// CM_DepthNet under the same block, and the model trains through it with the depth loss.
TEST(BevDet, TheDepthNetTypeIsAConfigChoice) {
  auto names = [](const torch::nn::Module& m) {
    std::vector<std::string> v;
    for (const auto& kv : m.named_parameters()) v.push_back(kv.key() + " " + c10::str(kv.value().sizes()));
    return v;
  };
  auto plain = tiny_model();
  EXPECT_EQ(names(*tiny_model("  depth_net: {type: conv}\n")), names(*plain));
  const std::vector<std::string> pn = names(*plain);
  EXPECT_NE(std::find(pn.begin(), pn.end(), "depth_net.weight [20, 16, 1, 1]"), pn.end());
  auto cm = tiny_model("  depth_net: {type: cm, mid_channels: 16, aspp_mid_channels: 8}\n");
  EXPECT_EQ(cm->blocks(), plain->blocks());
  FrameBatch b = ring_batch(*cm, 1, 400, 7);
  cm->train();
  auto out = cm->forward(b);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{1, 4, 16, 16, 4}));
  ASSERT_TRUE(out.aux_loss.defined());
  (out.logits.sum() + out.aux_loss).backward();
  int n = 0;
  for (const auto& kv : cm->named_parameters()) {
    if (kv.key().rfind("depth_net.", 0) != 0) continue;
    ++n;
    ASSERT_TRUE(kv.value().grad().defined()) << kv.key();
    EXPECT_GT(kv.value().grad().abs().sum().item<double>(), 0) << kv.key();
  }
  EXPECT_GT(n, 40);
}

// BEVDepth supervision: a training forward with LiDAR points adds the depth loss, and its gradient
// reaches the depth head; inference (eval mode, or no points) and loss_weight 0 add nothing.
TEST(BevDet, DepthLossFromLidarPointsInTrainingOnly) {
  auto m = tiny_model();
  const ModelContext ctx = models::testing::tiny_context();
  FrameBatch b = ring_batch(*m, 2, 400, 7);
  m->train();
  auto out = m->forward(b);
  ASSERT_TRUE(out.aux_loss.defined());
  EXPECT_GT(out.aux_loss.item<double>(), 0);
  out.aux_loss.backward();
  for (const auto& kv : m->named_parameters()) {
    if (kv.key().rfind("depth_net", 0) == 0) {
      EXPECT_GT(kv.value().grad().abs().sum().item<double>(), 0) << kv.key();
    }
  }
  m->reset_history();
  m->eval();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
  std::string y = tiny_yaml();
  auto off = models::create_model(
      ConfigNode::parse(y.replace(y.find("bins: 12"), 8, "bins: 12, loss_weight: 0"), "m.yaml"), ctx);
  off->train();
  EXPECT_FALSE(off->forward(b).aux_loss.defined());
}

// depth.target occupancy: the depth loss comes from FrameBatch::labels (the trainer's target),
// not from the LiDAR points, and only in training.
TEST(BevDet, OccupancyDepthTargetFromTheTrainingLabels) {
  register_baselines();
  std::string y = tiny_yaml();
  y.replace(y.find("bins: 12"), 8, "bins: 12, target: occupancy");
  auto m = models::create_model(ConfigNode::parse(y, "m.yaml"), models::testing::tiny_context());
  FrameBatch b = ring_batch(*m, 2, 400, 7);
  m->train();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());  // points but no labels
  m->reset_history();
  const auto dims = m->output_grid().dims;
  b.labels = torch::ones({2, dims.x(), dims.y(), dims.z()}, torch::kLong);  // every voxel occupied
  const auto out = m->forward(b);
  ASSERT_TRUE(out.aux_loss.defined());
  EXPECT_GT(out.aux_loss.item<double>(), 0);
  m->reset_history();
  m->eval();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
  y.replace(y.find("target: occupancy"), 17, "target: sonar");
  EXPECT_NE(test::error_of([&] {
              models::create_model(ConfigNode::parse(y, "m.yaml"), models::testing::tiny_context());
            }).find("depth.target"),
            std::string::npos);
}

// image_semantic_aux: a classifier on the lifted context features, trained on the annotated
// points where they project; training only, and only with point labels.
TEST(BevDet, ImageSemanticAuxTrainsTheContextOnPointLabels) {
  register_baselines();
  std::string y = tiny_yaml("  image_semantic_aux: 1.0\n  aux_points: 64\n");
  y.replace(y.find("bins: 12"), 8, "bins: 12, loss_weight: 0");  // the semantic term alone
  auto m = models::create_model(ConfigNode::parse(y, "m.yaml"), models::testing::tiny_context());
  const auto blocks = m->blocks();
  EXPECT_NE(std::find(blocks.begin(), blocks.end(), "image_aux"), blocks.end());
  FrameBatch b = ring_batch(*m, 2, 400, 7);
  m->train();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());  // no point labels
  m->reset_history();
  for (const auto& p : b.points) b.point_labels.push_back(torch::full({p.size(0)}, 1, torch::kUInt8));
  const auto out = m->forward(b);
  ASSERT_TRUE(out.aux_loss.defined());
  EXPECT_GT(out.aux_loss.item<double>(), 0);
  out.aux_loss.backward();
  for (const auto& kv : m->named_parameters())
    if (kv.key().rfind("image_aux", 0) == 0 || kv.key().rfind("depth_net", 0) == 0) {
      ASSERT_TRUE(kv.value().grad().defined()) << kv.key();
      EXPECT_GT(kv.value().grad().abs().sum().item<double>(), 0) << kv.key();
    }
  m->reset_history();
  m->eval();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
  y.replace(y.find("image_semantic_aux: 1.0"), 23, "image_semantic_aux: -1");
  EXPECT_NE(test::error_of([&] {
              models::create_model(ConfigNode::parse(y, "m.yaml"), models::testing::tiny_context());
            }).find("image_semantic_aux"),
            std::string::npos);
}

// depth.ray_input: the depth net reads each feature pixel's ego-frame ray as 3 more channels, so
// pitching the cameras (same images) changes the predicted depth; without it it cannot.
TEST(BevDet, RayInputFeedsTheEgoRaysToTheDepthNet) {
  const FrameBatch b = ring_batch(*tiny_model(), 1, 0, 5);
  FrameBatch pitched = b;
  const double a = 0.3;  // rad, about the ego x axis
  torch::Tensor R = torch::eye(4, torch::kDouble);
  R[1][1] = std::cos(a), R[1][2] = -std::sin(a), R[2][1] = std::sin(a), R[2][2] = std::cos(a);
  pitched.T_ego_from_cam = torch::matmul(R, b.T_ego_from_cam);
  for (bool rays : {false, true}) {
    std::string y = tiny_yaml();
    if (rays) y.replace(y.find("bins: 12"), 8, "bins: 12, ray_input: true");
    const LssCameraConfig cfg = LssCameraConfig::from_config(ConfigNode::parse(y, "m.yaml").child("network"), 1.0);
    EXPECT_EQ(cfg.depth_ray_input, rays);
    torch::nn::Module owner;
    LssCamera cam(owner, cfg, 4);
    EXPECT_EQ(owner.named_parameters()["depth_net.weight"].size(1), 16 + (rays ? 3 : 0));
    owner.eval();
    torch::NoGradGuard ng;
    const double change =
        (cam.lift(b, false, "t").depth - cam.lift(pitched, false, "t").depth).abs().max().item<double>();
    if (rays) EXPECT_GT(change, 1e-4);
    else EXPECT_EQ(change, 0.0);
  }
  const Frustum fr = frustum_rays(b.cameras, b.img_aug, 1, 64, 48, 8, 6, models::ProjectionMode::kDistortionAware);
  const torch::Tensor ch = ego_ray_channels(fr, b.T_ego_from_cam, 6, 8);
  ASSERT_EQ(ch.sizes(), (std::vector<int64_t>{3, 3, 6, 8}));
  // Unit rays where the camera model gives one, zeros elsewhere.
  const torch::Tensor norm = ch.pow(2).sum(1).sqrt();
  EXPECT_NEAR(norm.max().item<double>(), 1.0, 1e-5);
}

// depth.lidar_oracle: the lifted depth is the one-hot of the LiDAR target where a point falls and
// zero elsewhere, in training and inference, whatever the depth net says.
TEST(BevDet, LidarOracleLiftsEachCellAtItsPointsBinOnly) {
  const FrameBatch b = ring_batch(*tiny_model(), 1, 400, 9);
  std::string y = tiny_yaml();
  y.replace(y.find("bins: 12"), 8, "bins: 12, lidar_oracle: true");
  const LssCameraConfig cfg = LssCameraConfig::from_config(ConfigNode::parse(y, "m.yaml").child("network"), 1.0);
  ASSERT_TRUE(cfg.depth_oracle);
  torch::nn::Module owner;
  LssCamera cam(owner, cfg, 4);
  for (bool training : {true, false}) {
    training ? owner.train() : owner.eval();
    const LssCamera::Lifted l = cam.lift(b, training, "t");
    const int64_t fH = l.depth.size(2), fW = l.depth.size(3);
    const models::DepthBins bins{cfg.depth_min_m, (cfg.depth_max_m - cfg.depth_min_m) / double(cfg.depth_bins),
                                 cfg.depth_bins};
    const torch::Tensor t = models::lidar_depth_bins(b.points, b.lidar_aug, b.cameras, b.T_ego_from_cam, b.img_aug,
                                                     cfg.image_w, cfg.image_h, fW, fH, bins, cfg.projection);
    ASSERT_GT((t > 0).sum().item<int64_t>(), 0) << "no cell has a point";
    const torch::Tensor sum = l.depth.sum(1);
    EXPECT_TRUE(torch::equal(sum, (t > 0).to(sum.dtype())));
    EXPECT_TRUE(torch::equal(l.depth.argmax(1).masked_select(t > 0), (t - 1).masked_select(t > 0)));
  }
  FrameBatch no_points = b;
  no_points.points.clear();
  EXPECT_THROW(cam.lift(no_points, false, "t"), c10::Error);
}

TEST(BevDet, OverfitsTwoFrames) {
  auto m = tiny_model("", 1);
  std::vector<FrameBatch> frames;
  std::vector<torch::Tensor> targets;
  models::testing::two_box_frames(*m, 2, &frames, &targets);
  const models::testing::OverfitResult r = models::testing::overfit(*m, frames, targets, 60, 4);
  EXPECT_LT(r.last_loss, 0.5 * r.first_loss) << "first " << r.first_loss << " last " << r.last_loss;
  EXPECT_GT(r.miou, 0.5);
}

}  // namespace
}  // namespace hocc::baselines
