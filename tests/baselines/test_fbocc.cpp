// The FB-OCC-style baseline: the 3D LSS pool against hand-computed sums (and its Z collapse against
// the BEV pool), the deblock against conv_transpose3d, the depth-aware weighting (depth sampling
// and an anchor of weight 0 contributing nothing), shapes, gradient flow into every block, the
// voxel history, saving and loading the weights, config errors and overfitting two frames.
#include <gtest/gtest.h>

#include <sstream>

#include "baselines/baselines.h"
#include "baselines/fbocc.h"
#include "core/config.h"
#include "core/error.h"
#include "models/test_util.h"

namespace hocc::baselines {
namespace {

using models::FrameBatch;
using models::ModelContext;

// 32 x 32 x 8 grid; voxel_stride 4: an 8 x 8 x 2 volume, the head's deblock at 16 x 16 x 4.
std::string tiny_yaml(const std::string& extra = "", int past = 2, int output_stride = 2) {
  return "model: fbocc\nseed: 3\nnetwork:\n  past_frames: " + std::to_string(past) +
         "\n  image_size: [64, 48]\n  output_stride: " + std::to_string(output_stride) +
         "\n  voxel_stride: 4\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  depth: {min_m: 0.1, max_m: 2.5, bins: 12}\n  context_channels: 8\n"
         "  backward_projection: {heads: 2, dropout: 0.0}\n"
         "  voxel_encoder: {channels: [8, 16, 16], strides: [1, 2, 2], blocks: 1, fpn_channels: 8}\n"
         "  head: {channels: 8}\n" +
         extra;
}

std::shared_ptr<models::OccupancyModel> tiny_model(const std::string& extra = "", int past = 2, int output_stride = 2) {
  register_baselines();
  return models::create_model(ConfigNode::parse(tiny_yaml(extra, past, output_stride), "fbocc.yaml"),
                              models::testing::tiny_context());
}

FrameBatch tiny_batch(const models::OccupancyModel& m, int64_t B, uint64_t seed) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(3, 320, 240, &cams, &T);
  FrameBatch b = models::synthetic_batch(m, models::testing::tiny_context(), cams, T, B, 10, seed);
  b.points.clear();  // camera-only: no LiDAR needed
  return b;
}

TEST(FbOccPool, OneHotDepthLandsInItsVoxelAndTheZCollapseIsTheBevPool) {
  // B = 1, N = 1, D = 2, P = 2 pixels, C = 2; a 2 x 2 grid of 1 m cells from (0, 0), z [-1, 1) in 2 slabs.
  models::BevGrid g{0.0, 0.0, 1.0, 2, 2};
  torch::Tensor depth = torch::tensor({0.f, 1.f, 1.f, 0.f}).view({1, 2, 1, 2});  // pixel 0 -> bin 1, pixel 1 -> bin 0
  torch::Tensor ctx = torch::tensor({1.f, 2.f, 10.f, 20.f}).view({1, 2, 1, 2});
  torch::Tensor pts = torch::zeros({1, 1, 2, 2, 3}, torch::kDouble);
  auto set = [&](int d, int p, double x, double y, double z) {
    pts[0][0][d][p][0] = x;
    pts[0][0][d][p][1] = y;
    pts[0][0][d][p][2] = z;
  };
  set(0, 0, 0.5, 0.5, -0.5);  // weight 0
  set(1, 0, 1.5, 0.5, 0.5);   // voxel (z 1, x 1, y 0): ctx of pixel 0 = (1, 10)
  set(0, 1, 0.2, 1.9, -0.2);  // voxel (z 0, x 0, y 1): ctx of pixel 1 = (2, 20)
  set(1, 1, 0.2, 1.9, 0.7);   // weight 0
  torch::Tensor valid = torch::ones({1, 1, 2}, torch::kBool);
  torch::Tensor vol = lss_pool_3d(depth, ctx, pts, valid, g, -1.0, 1.0, 2);
  ASSERT_EQ(vol.sizes(), (std::vector<int64_t>{1, 2, 2, 2, 2}));
  torch::Tensor want = torch::zeros({1, 2, 2, 2, 2});
  want[0][0][1][1][0] = 1.f;
  want[0][1][1][1][0] = 10.f;
  want[0][0][0][0][1] = 2.f;
  want[0][1][0][0][1] = 20.f;
  EXPECT_TRUE(torch::equal(vol, want)) << vol;

  // Random depth, context and points: the Z-collapsed pool is the volume summed over Z.
  torch::manual_seed(5);
  const int64_t D = 6, fH = 3, fW = 4, N = 2, B = 2;
  torch::Tensor d2 = torch::softmax(torch::randn({B * N, D, fH, fW}), 1), c2 = torch::randn({B * N, 5, fH, fW});
  torch::Tensor p2 = torch::rand({B, N, D, fH * fW, 3}, torch::kDouble) * 2.4 - 0.2;
  p2.select(4, 2).sub_(1.2);  // z in [-1.4, 1.0): some below the range
  torch::Tensor v2 = torch::rand({B, N, fH * fW}) > 0.2;
  torch::Tensor bev = lss_pool(d2, c2, p2, v2, g, -1.0, 1.0);
  torch::Tensor vol3 = lss_pool_3d(d2, c2, p2, v2, g, -1.0, 1.0, 3);
  EXPECT_TRUE(torch::allclose(bev, vol3.sum(2), 1e-5, 1e-6));
  EXPECT_GT(bev.abs().sum().item<double>(), 0);
}

TEST(FbOccHead, DeblockAsConvAndShuffleEqualsConvTranspose3d) {
  torch::manual_seed(2);
  Deconv3dK2 up(5, 3);
  torch::Tensor x = torch::randn({2, 5, 3, 4, 2});
  torch::Tensor got = up->forward(x);
  torch::Tensor want = torch::conv_transpose3d(x, up->weight, {}, 2);
  ASSERT_EQ(got.sizes(), want.sizes());
  EXPECT_TRUE(torch::allclose(got, want, 1e-5, 1e-6)) << (got - want).abs().max();
}

TEST(FbOccDepth, AnchorsReadTheProbabilityOfTheirDistancesBin) {
  // D = 4 bins at 1, 2, 3, 4 m; a 3 x 5 feature grid of a 9 x 5 input (feature pixel j <-> u = 2 j).
  torch::Tensor depth = torch::zeros({1, 4, 3, 5});
  depth[0][2][1][2] = 1.f;
  depth[0][2][1][1] = 0.5f;
  torch::Tensor bins = torch::tensor({1.0, 2.0, 3.0, 4.0}, torch::kDouble);
  const double nan = std::nan("");
  torch::Tensor uv =
      torch::tensor({4.0, 2.0, 4.0, 2.0, 3.0, 2.0, -5.0, 2.0, nan, nan, 4.0, 2.0}, torch::kDouble).view({1, 1, 6, 2});
  torch::Tensor dist = torch::tensor({3.1, 1.2, 2.9, 3.0, 3.0, 40.0}, torch::kDouble).view({1, 1, 6});
  torch::Tensor p = depth_at_anchors(depth, uv, dist, bins, 9, 5);
  ASSERT_EQ(p.sizes(), (std::vector<int64_t>{1, 1, 6}));
  EXPECT_FLOAT_EQ(p[0][0][0].item<float>(), 1.f);    // bin 2 at its pixel
  EXPECT_FLOAT_EQ(p[0][0][1].item<float>(), 0.f);    // bin 0 there is empty
  EXPECT_FLOAT_EQ(p[0][0][2].item<float>(), 0.75f);  // half-way between pixels 1 (0.5) and 2 (1)
  EXPECT_FLOAT_EQ(p[0][0][3].item<float>(), 0.f);    // outside the image
  EXPECT_FLOAT_EQ(p[0][0][4].item<float>(), 0.f);    // no projection
  EXPECT_FLOAT_EQ(p[0][0][5].item<float>(), 0.f);    // beyond the range: clamped to the last bin
}

TEST(FbOccAttention, AnAnchorOfDepthWeightZeroContributesNothing) {
  torch::manual_seed(4);
  models::CrossAttnConfig cfg;
  cfg.channels = 8;
  cfg.heads = 2;
  cfg.levels = 1;
  cfg.points_per_anchor = 2;
  cfg.z_anchors_m = {0.0, 1.0};
  cfg.dropout = 0.0;
  models::SpatialCrossAttention sca(cfg, 8);
  {
    torch::NoGradGuard ng;  // non-uniform attention weights
    sca->attn->weight.normal_(0, 0.5);
  }
  const int64_t X = 3, Y = 3, A = 2, Q = X * Y * A;
  torch::Tensor query = torch::randn({1, 8, X, Y});
  std::vector<torch::Tensor> feats{torch::randn({1, 8, 6, 8})};
  models::CameraProjection proj;
  proj.loc = torch::rand({1, 1, Q, 2}) * 0.6 + 0.2;
  proj.valid = torch::ones({1, 1, Q}, torch::kBool);
  // Anchor 1 of every cell elsewhere in the image: only anchor 1's samples change.
  models::CameraProjection moved = proj;
  moved.loc = proj.loc.clone();
  moved.loc.view({1, 1, X * Y, A, 2}).select(3, 1).copy_(torch::rand({1, 1, X * Y, 2}) * 0.6 + 0.2);

  torch::Tensor plain = sca->forward(query, feats, proj, 1);
  torch::Tensor ones = torch::ones({1, 1, Q});
  EXPECT_TRUE(torch::allclose(sca->forward(query, feats, proj, 1, ones), plain, 1e-6, 1e-7));  // weight 1 = absent
  EXPECT_FALSE(torch::allclose(sca->forward(query, feats, moved, 1, ones), plain, 1e-4, 1e-5));

  torch::Tensor w = torch::ones({1, 1, X * Y, A});
  w.select(3, 1).zero_();
  w = w.view({1, 1, Q});
  torch::Tensor a = sca->forward(query, feats, proj, 1, w);
  torch::Tensor b = sca->forward(query, feats, moved, 1, w);
  EXPECT_TRUE(torch::allclose(a, b, 1e-6, 1e-7)) << (a - b).abs().max();
  EXPECT_FALSE(torch::allclose(a, plain, 1e-4, 1e-5));
}

TEST(FbOcc, OutputShapeAndGradientsReachEveryBlock) {
  auto m = tiny_model();
  FrameBatch b = tiny_batch(*m, 2, 5);
  auto out = m->forward(b);
  ASSERT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 4, 16, 16, 4}));
  torch::manual_seed(1);
  (out.logits * torch::randn(out.logits.sizes())).sum().backward();
  for (const std::string& block : m->blocks()) {
    double g = 0;
    for (const auto& kv : m->named_parameters())
      if (kv.key().rfind(block + ".", 0) == 0 && kv.value().grad().defined())
        g += kv.value().grad().abs().sum().item<double>();
    EXPECT_GT(g, 0) << block;
  }
  for (const char* p :
       {"backward_projection.cross_attn.value_conv.weight", "backward_projection.self_attn.offsets.weight",
        "backward_projection.embedding", "image_backbone.stem.conv.weight"}) {
    const torch::Tensor* t = m->named_parameters().find(p);
    ASSERT_NE(t, nullptr) << p;
    EXPECT_GT(t->grad().abs().sum().item<double>(), 0) << p;
  }
  const std::vector<std::string> want{"image_backbone", "image_neck",    "depth_net",  "backward_projection",
                                      "history",        "voxel_encoder", "voxel_neck", "head"};
  EXPECT_EQ(m->blocks(), want);
  EXPECT_EQ(m->name(), "fbocc");
  EXPECT_EQ(models::model_entry("fbocc").display_name, "FB-OCC");

  // Output stride 1: the head's 16 x 16 x 4 logits upsampled to the full grid.
  auto full = tiny_model("", 0, 1);
  EXPECT_EQ(full->forward(tiny_batch(*full, 1, 6)).logits.sizes(), (std::vector<int64_t>{1, 4, 32, 32, 8}));
}

TEST(FbOcc, HistoryChangesTheOutputAndResetDropsIt) {
  auto m = tiny_model();
  m->eval();
  torch::NoGradGuard ng;
  FrameBatch b1 = tiny_batch(*m, 1, 21), b2 = tiny_batch(*m, 1, 22);
  b2.sequence_start = torch::tensor({false});  // b2 continues b1's sequence
  torch::Tensor first = m->forward(b1).logits;
  torch::Tensor with_history = m->forward(b2).logits;
  m->reset_history();
  torch::Tensor fresh = m->forward(b2).logits;
  EXPECT_FALSE(torch::allclose(with_history, fresh, 1e-4, 1e-5));
  m->reset_history();
  EXPECT_TRUE(torch::allclose(m->forward(b1).logits, first, 1e-5, 1e-6));
  // History off: every frame is a sequence start.
  m->set_history_enabled(false);
  EXPECT_TRUE(torch::allclose(m->forward(b2).logits, fresh, 1e-5, 1e-6));
}

TEST(FbOcc, WeightsRoundTripThroughTorchSave) {
  // A model saved after a few steps (BatchNorm running statistics moved) and loaded into a model
  // built from another seed predicts the same logits: every parameter and buffer is registered.
  auto m = tiny_model("", 1);
  std::vector<FrameBatch> frames;
  std::vector<torch::Tensor> targets;
  models::testing::two_box_frames(*m, 2, &frames, &targets);
  models::testing::overfit(*m, frames, targets, 3, 4);
  m->eval();
  torch::NoGradGuard ng;
  m->reset_history();
  const torch::Tensor want = m->forward(frames[0]).logits;
  std::stringstream s;
  torch::save(std::static_pointer_cast<torch::nn::Module>(m), s);
  std::string y = tiny_yaml("", 1);
  register_baselines();
  auto m2 = models::create_model(ConfigNode::parse(y.replace(y.find("seed: 3"), 7, "seed: 9"), "fbocc.yaml"),
                                 models::testing::tiny_context());
  m2->eval();
  EXPECT_FALSE(torch::equal(m2->forward(frames[0]).logits, want));  // another seed, other weights
  auto base = std::static_pointer_cast<torch::nn::Module>(m2);
  torch::load(base, s);
  m2->reset_history();
  EXPECT_TRUE(torch::equal(m2->forward(frames[0]).logits, want));
}

TEST(FbOcc, ConfigErrorsNameTheKey) {
  register_baselines();
  auto expect_error = [](const std::string& yaml, const std::string& needle) {
    models::testing::expect_config_error(yaml, needle, models::testing::tiny_context());
  };
  std::string y = tiny_yaml();
  expect_error(y.replace(y.find("voxel_stride: 4"), 15, "voxel_stride: 3"), "network.voxel_stride");
  y = tiny_yaml("", 2, 4);  // the deblock (voxel_stride / 2 = 2) is finer than output stride 4
  expect_error(y, "network.voxel_stride");
  y = tiny_yaml();  // 8 z voxels: stride 8 fits, the 3.2 m x / y (32 voxels) too; 16 does not
  expect_error(y.replace(y.find("voxel_stride: 4"), 15, "voxel_stride: 16"), "network.voxel_stride");
  expect_error(tiny_yaml("", 4), "network.past_frames");
  expect_error(tiny_yaml("", -1), "network.past_frames");
  expect_error(tiny_yaml("  modality: both\n"), "network.modality");
  y = tiny_yaml();
  expect_error(y.replace(y.find("heads: 2"), 8, "heads: 3"), "network.backward_projection.heads");
  y = tiny_yaml();
  expect_error(y.replace(y.find("strides: [1, 2, 2]"), 18, "strides: [1, 3, 2]"), "network.voxel_encoder.strides");
}

TEST(FbOcc, OverfitsTwoFrames) {
  auto m = tiny_model("", 1);
  std::vector<FrameBatch> frames;
  std::vector<torch::Tensor> targets;
  models::testing::two_box_frames(*m, 2, &frames, &targets);
  // 100 steps (BEVDet's test: 60): the random BEV embedding and the deeper 3D stack start slower
  // (at 60 steps the loss has fallen 4x, the two boxes are not yet apart).
  const models::testing::OverfitResult r = models::testing::overfit(*m, frames, targets, 100, 4);
  EXPECT_LT(r.last_loss, 0.5 * r.first_loss) << "first " << r.first_loss << " last " << r.last_loss;
  EXPECT_GT(r.miou, 0.5);
}

}  // namespace
}  // namespace hocc::baselines
