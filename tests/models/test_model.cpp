// HumanoidOcc assembled from its config: shapes, parameter counts of the two configs, config
// errors, ablation variants, determinism, model-info and overfitting a two-frame synthetic set.
#include <gtest/gtest.h>

#include "core/config.h"
#include "core/error.h"
#include "models/humanoidocc.h"
#include "models/losses.h"
#include "models/test_util.h"

namespace hocc::models {
namespace {

// A tiny network on a 3.2 x 3.2 x 0.8 m grid (32 x 32 x 8 at 0.1 m; BEV 16 x 16).
std::string tiny_yaml(const std::string& extra = "", const std::string& modality = "both", int past = 1) {
  return "model: humanoidocc\nseed: 3\nnetwork:\n"
         "  modality: " +
         modality + "\n  past_frames: " + std::to_string(past) + "\n" +
         "  image_size: [64, 48]\n  output_stride: 2\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  pillars: {max_points: 8, max_pillars: 1000}\n  pfn_channels: 8\n"
         "  second: {channels: [8, 16, 16], layers: [0, 1, 1], strides: [1, 2, 2], up_strides: [1, 2, 4], up_channels: "
         "8}\n"
         "  query_channels: 16\n"
         "  cross_attention: {channels: 16, heads: 2, levels: 1, points_per_anchor: 2, z_anchors_m: [-0.2, 0.2], "
         "dropout: 0.0}\n"
         "  fused_channels: 16\n"
         "  bev_encoder: {channels: [8, 16, 16], blocks: [1, 1, 1], neck_mid: 16, out_channels: 16}\n"
         "  head: {height_channels: 4, blocks3d: 1}\n" +
         extra;
}

using testing::tiny_context;

TEST(HumanoidOcc, SmallConfigForwardShapeAndParameterCount) {
  auto ctx = testing::home_context();
  auto model = load_model(testing::model_config_path("humanoidocc_small.yaml"), ctx);
  const int64_t params = count_parameters(*model);
  // models.md 13.3: 1.90 M (measured on the reference prototype).
  EXPECT_GT(params, 1.75e6);
  EXPECT_LT(params, 2.05e6);
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(6, 960, 768, &cams, &T);
  FrameBatch b = synthetic_batch(*model, ctx, cams, T, 1, 2000, 1);
  model->eval();
  torch::NoGradGuard ng;
  ModelOutput out = model->forward(b);
  // Full-resolution output from the 100 x 100 BEV (bev_stride 2, output_stride 1).
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{1, 14, 200, 200, 24}));
  EXPECT_EQ(model->output_grid().dims, Eigen::Vector3i(200, 200, 24));
  EXPECT_TRUE(torch::isfinite(out.logits).all().item<bool>());
}

TEST(HumanoidOcc, PaperConfigParameterCountWithinTwoPercentOfReport) {
  auto model = load_model(testing::model_config_path("humanoidocc_paper.yaml"), testing::home_context());
  const double params = double(count_parameters(*model));
  EXPECT_LT(std::abs(params - 40.5e6) / 40.5e6, 0.02) << params;
  EXPECT_EQ(model->image_size(), (std::pair<int64_t, int64_t>{960, 768}));
}

TEST(HumanoidOcc, ConfigErrorsNameTheKey) {
  auto expect_error = [](const std::string& yaml, const std::string& needle) {
    try {
      create_model(ConfigNode::parse(yaml, "m.yaml"), tiny_context());
      ADD_FAILURE() << "no error for " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(tiny_yaml("  colour: red\n"), "network.colour");
  expect_error(tiny_yaml("", "both", 4), "network.past_frames");
  expect_error(tiny_yaml("", "radar"), "network.modality");
  expect_error(tiny_yaml("  image_input: undistorted\n"), "network.image_input");
  std::string y = tiny_yaml();
  expect_error(y.replace(y.find("humanoidocc"), 11, "nosuchnet"), "model");
}

FrameBatch tiny_batch(const OccupancyModel& m, const ModelContext& ctx, uint64_t seed) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(2, 320, 240, &cams, &T);
  return synthetic_batch(m, ctx, cams, T, 2, 500, seed);
}

TEST(HumanoidOcc, AblationVariantsRunAndGradientsReachEveryBlock) {
  auto ctx = tiny_context();
  for (std::string modality : {"both", "camera", "lidar"}) {
    for (std::string proj : {"distortion_aware", "pinhole"}) {
      if (modality == "lidar" && proj == "pinhole") continue;
      for (int past : {0, 2}) {
        auto m = create_model(ConfigNode::parse(tiny_yaml("  projection: " + proj + "\n", modality, past), "t"), ctx);
        FrameBatch b = tiny_batch(*m, ctx, 5);
        ModelOutput o = m->forward(b);
        ASSERT_EQ(o.logits.sizes(), (std::vector<int64_t>{2, 4, 16, 16, 4})) << modality;
        o.logits.square().mean().backward();
        for (const auto& blk : m->blocks()) {
          if (blk == "bev_position") continue;  // zero-initialised offsets / attention: no gradient at step 0
          double g = 0;
          for (const auto& p : m->named_children()[blk]->parameters())
            if (p.grad().defined()) g += p.grad().abs().sum().item<double>();
          EXPECT_GT(g, 0.0) << modality << " " << proj << " past " << past << ": no gradient in " << blk;
        }
      }
    }
  }
  // Undistorted input with pinhole projection is accepted.
  auto m = create_model(ConfigNode::parse(tiny_yaml("  image_input: undistorted\n  projection: pinhole\n"), "t"), ctx);
  EXPECT_EQ(m->forward(tiny_batch(*m, ctx, 2)).logits.size(1), 4);
}

TEST(HumanoidOcc, PointLabelAuxiliaryLossesReachTheirBranches) {
  auto ctx = tiny_context();
  auto m = create_model(
      ConfigNode::parse(tiny_yaml("  image_semantic_aux: 0.5\n  lidar_semantic_aux: 0.25\n  aux_points: 64\n"), "t"),
      ctx);
  FrameBatch b = tiny_batch(*m, ctx, 4);
  // Without point labels (inference, or a loader that has none) there is no auxiliary term.
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
  for (const auto& p : b.points)
    b.point_labels.push_back(torch::randint(1, 4, {p.size(0)}, torch::kLong).to(torch::kUInt8));
  ModelOutput o = m->forward(b);
  ASSERT_TRUE(o.aux_loss.defined());
  EXPECT_TRUE(std::isfinite(o.aux_loss.item<double>()));
  EXPECT_GT(o.aux_loss.item<double>(), 0.0);
  // The auxiliary term alone trains the image backbone and the LiDAR backbone (and its classifiers).
  o.aux_loss.backward();
  for (const std::string blk : {"image_backbone", "lidar_backbone", "image_aux", "lidar_aux"}) {
    double g = 0;
    for (const auto& p : m->named_children()[blk]->parameters())
      if (p.grad().defined()) g += p.grad().abs().sum().item<double>();
    EXPECT_GT(g, 0.0) << blk;
  }
  m->eval();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
  // Errors name the key.
  try {
    create_model(ConfigNode::parse(tiny_yaml("  image_semantic_aux: 1.0\n", "lidar"), "t"), ctx);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("image_semantic_aux"), std::string::npos) << e.what();
  }
}

TEST(HumanoidOcc, PaintingScoresTheSweepsVoxelsAndTrainsThePainter) {
  auto ctx = tiny_context();
  auto plain = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  auto m =
      create_model(ConfigNode::parse(tiny_yaml("  painting: {aux: 0.5, local_channels: 4, hidden: 8}\n"), "t"), ctx);
  EXPECT_GT(count_parameters(*m), count_parameters(*plain));
  FrameBatch b = tiny_batch(*m, ctx, 5);
  for (const auto& p : b.points)
    b.point_labels.push_back(torch::randint(1, 4, {p.size(0)}, torch::kLong).to(torch::kUInt8));
  ModelOutput o = m->forward(b);
  ASSERT_TRUE(o.aux_loss.defined());
  EXPECT_GT(o.aux_loss.item<double>(), 0.0);
  // The occupancy loss alone reaches the painter (its scores are part of the logits).
  o.logits.square().mean().backward();
  double g = 0;
  for (const auto& p : m->named_children()["painter"]->parameters())
    if (p.grad().defined()) g += p.grad().abs().sum().item<double>();
  EXPECT_GT(g, 0.0);
  // `painting: false` is off (an override of a config that has it); anything else names the key.
  auto off = create_model(ConfigNode::parse(tiny_yaml("  painting: false\n"), "t"), ctx);
  EXPECT_EQ(count_parameters(*off), count_parameters(*plain));
  for (const auto& [yaml, modality] :
       std::vector<std::pair<std::string, std::string>>{{"  painting: true\n", "both"},
                                                        {"  painting: {aux: 1.0}\n", "lidar"},
                                                        {"  painting: {aux: -1}\n", "both"}}) {
    try {
      create_model(ConfigNode::parse(tiny_yaml(yaml, modality), "t"), ctx);
      ADD_FAILURE() << "no error for " << yaml << " with " << modality;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("painting"), std::string::npos) << e.what();
    }
  }
}

TEST(HumanoidOcc, DeterministicForASeed) {
  auto ctx = tiny_context();
  auto a = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  auto b = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  a->eval();
  b->eval();
  FrameBatch x = tiny_batch(*a, ctx, 9);
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::equal(a->forward(x).logits, b->forward(x).logits));
}

TEST(HumanoidOcc, WeightsRoundTripThroughTorchSaveAndLoad) {
  auto ctx = tiny_context();
  auto a = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  std::string y = tiny_yaml();
  auto b = create_model(ConfigNode::parse(y.replace(y.find("seed: 3"), 7, "seed: 4"), "t"), ctx);
  FrameBatch x = tiny_batch(*a, ctx, 9);
  a->train();
  a->forward(x);  // moves the BN running statistics away from their initial values
  const std::string path = ::testing::TempDir() + "/hocc_models_weights.pt";
  torch::save(std::static_pointer_cast<torch::nn::Module>(a), path);
  std::shared_ptr<torch::nn::Module> bm = b;
  torch::load(bm, path);
  a->eval();
  b->eval();
  a->reset_history();
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::equal(a->forward(x).logits, b->forward(x).logits));
}

TEST(HumanoidOcc, ModelInfoCoversEveryParameter) {
  auto ctx = tiny_context();
  auto m = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  auto info = model_info(*m, tiny_batch(*m, ctx, 1));
  int64_t total = 0;
  for (const auto& b : info) {
    total += b.params;
    if (b.name != "bev_position") {
      EXPECT_GT(b.gflops, 0.0) << b.name;
    }
  }
  EXPECT_EQ(total, count_parameters(*m));
  EXPECT_NE(format_model_info(info).find("cross_attention"), std::string::npos);
}

TEST(Labels, DownsampleAndUpsample) {
  torch::Tensor y = torch::zeros({1, 2, 2, 4}, torch::kLong);  // two coarse voxels along z
  y[0][0][0][0] = 3;
  y[0][1][1][1] = 3;
  y[0][0][1][0] = 2;  // first coarse voxel: 3 x2, 2 x1 -> 3
  y.select(3, 2).fill_(255);
  y.select(3, 3).fill_(255);  // second: all ignore
  torch::Tensor d = downsample_labels(y, 2, 0, 255);
  EXPECT_TRUE(torch::equal(d, torch::tensor({3, 255}, torch::kLong).view({1, 1, 1, 2})));
  torch::Tensor f = torch::zeros({1, 2, 2, 2}, torch::kLong);  // all free
  EXPECT_EQ(downsample_labels(f, 2, 0, 255).item<int64_t>(), 0);
  torch::Tensor l = torch::randn({1, 3, 2, 2, 2});
  torch::Tensor u = upsample_logits(l, 2);
  EXPECT_EQ(u.sizes(), (std::vector<int64_t>{1, 3, 4, 4, 4}));
  EXPECT_TRUE(torch::equal(u.select(2, 3).select(2, 1).select(2, 2), l.select(2, 1).select(2, 0).select(2, 1)));
}

// Two frames of a synthetic scene: floor (class 1) and a box (class 2, 3 in the second frame),
// LiDAR points on occupied voxels; the network must fit them.
TEST(HumanoidOcc, OverfitsTwoFrames) {
  auto ctx = tiny_context();
  auto m = create_model(ConfigNode::parse(tiny_yaml(), "t"), ctx);
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(2, 320, 240, &cams, &T);
  torch::manual_seed(11);
  std::vector<FrameBatch> frames;
  std::vector<torch::Tensor> targets;
  for (int f = 0; f < 2; ++f) {
    torch::Tensor lab = torch::zeros({1, 32, 32, 8}, torch::kLong);
    lab.narrow(3, 0, 2).fill_(1);                                               // floor, z < -0.2
    lab.narrow(1, 8 + 8 * f, 8).narrow(2, 4, 10).narrow(3, 2, 4).fill_(2 + f);  // a box
    torch::Tensor occ = (lab[0] != 0).nonzero().to(torch::kFloat);
    torch::Tensor pts = torch::cat(
        {(occ + torch::rand_like(occ)) * 0.1f - torch::tensor({1.6f, 1.6f, 0.4f}), torch::rand({occ.size(0), 1})}, 1);
    FrameBatch b = synthetic_batch(*m, ctx, cams, T, 1, 10, 100 + f);
    b.points = {pts};
    b.sequence_start = torch::tensor({f == 0});
    frames.push_back(b);
    targets.push_back(downsample_labels(lab, 2, 0, 255));
  }
  // 160 steps: at 60 the fit was still half-way (loss 5.1 of 15.8 and mIoU 0.46 on an AMD EPYC,
  // above 0.6 on the machines before it: the BLAS kernels' float order decides); at 160 the loss
  // is 0.41 and mIoU 0.77 there.
  const testing::OverfitResult r = testing::overfit(*m, frames, targets, 160, 4);
  EXPECT_LT(r.last_loss, 0.35 * r.first_loss) << "first " << r.first_loss << " last " << r.last_loss;
  // mIoU over the occupied classes on the training frames, eval mode.
  EXPECT_GT(r.miou, 0.6);
}

TEST(HumanoidOcc, FullResolutionOutputFromACoarseBev) {
  // bev_stride 2, output_stride 1: BEV 16 x 16, logits on the whole 32 x 32 x 8 grid.
  auto ctx = tiny_context();
  std::string y = tiny_yaml("  bev_stride: 2\n  lidar_skip: occupancy_intensity\n");
  y.replace(y.find("output_stride: 2"), 16, "output_stride: 1");
  auto m = create_model(ConfigNode::parse(y, "t"), ctx);
  EXPECT_EQ(m->output_stride(), 1);
  EXPECT_EQ(m->output_grid().dims, Eigen::Vector3i(32, 32, 8));
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(2, 320, 240, &cams, &T);
  FrameBatch b = synthetic_batch(*m, ctx, cams, T, 2, 500, 4);
  ModelOutput out = m->forward(b);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 4, 32, 32, 8}));
  out.logits.sum().backward();
  for (const auto& p : m->named_parameters()) EXPECT_TRUE(p.value().grad().defined()) << p.key();
}

TEST(HumanoidOcc, StrideErrorsNameTheKey) {
  auto ctx = tiny_context();
  for (const auto& [extra, key] : std::vector<std::pair<std::string, std::string>>{
           {"  bev_stride: 3\n", "bev_stride"}, {"  lidar_skip: occupancy\n", "lidar_skip"}}) {
    std::string y = tiny_yaml(extra, key == "lidar_skip" ? "camera" : "both");
    try {
      create_model(ConfigNode::parse(y, "m.yaml"), ctx);
      ADD_FAILURE() << "no error for " << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(LidarOccupancy, MarksTheVoxelsHoldingPoints) {
  const GridSpec g = GridSpec::from_range(Eigen::Vector3d(-1, -1, -0.5), Eigen::Vector3d(1, 1, 0.5), 0.5);  // 4 x 4 x 2
  torch::Tensor p0 = torch::tensor({{-0.9f, -0.9f, -0.4f, 0.f}, {0.6f, 0.1f, 0.2f, 1.f}, {5.f, 0.f, 0.f, 0.f}});
  torch::Tensor p1 = torch::tensor({{0.99f, 0.99f, 0.49f, 0.f}});
  torch::Tensor occ = lidar_occupancy({p0, p1}, g);  // [B, 1, Z, X, Y]
  EXPECT_EQ(occ.sizes(), (std::vector<int64_t>{2, 1, 2, 4, 4}));
  EXPECT_EQ(occ.sum().item<float>(), 3.f);  // the point at x = 5 is outside
  torch::Tensor p2 = torch::tensor({{0.1f, 0.1f, 0.1f, 0.2f}, {0.2f, 0.2f, 0.2f, 0.6f}});
  torch::Tensor oi = lidar_occupancy({p2}, g, true);
  EXPECT_EQ(oi.sizes(), (std::vector<int64_t>{1, 2, 2, 4, 4}));
  EXPECT_FLOAT_EQ(oi[0][1][1][2][2].item<float>(), 0.4f);  // mean intensity of the two points
  EXPECT_EQ(oi[0][0].sum().item<float>(), 1.f);
  EXPECT_EQ(occ[0][0][0][0][0].item<float>(), 1.f);
  EXPECT_EQ(occ[0][0][1][3][2].item<float>(), 1.f);
  EXPECT_EQ(occ[1][0][1][3][3].item<float>(), 1.f);
}

}  // namespace
}  // namespace hocc::models
