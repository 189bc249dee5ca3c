// The BEVFusion-style baseline: shapes of each block against the config, gradients into both
// branches, the LiDAR and the cameras each changing the output, the temporal queue, the optional
// depth loss, config errors and overfitting two frames.
#include <gtest/gtest.h>

#include "baselines/baselines.h"
#include "baselines/bevfusion.h"
#include "core/config.h"
#include "core/error.h"
#include "models/test_util.h"

namespace hocc::baselines {
namespace {

using models::FrameBatch;
using models::ModelContext;

std::string tiny_yaml(const std::string& extra = "", int past = 0) {
  return "model: bevfusion\nseed: 5\nnetwork:\n  past_frames: " + std::to_string(past) +
         "\n  image_size: [64, 48]\n  output_stride: 1\n  bev_stride: 2\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [1, 2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  depth: {min_m: 0.1, max_m: 2.5, bins: 12}\n  context_channels: 8\n"
         "  pillars: {max_points: 8, max_pillars: 400}\n  pfn_channels: 8\n  fused_channels: 16\n"
         "  decoder: {channels: [16, 32], layers: [1, 1], strides: [1, 2], up_strides: [1, 2], up_channels: 16}\n"
         "  head: {height_channels: 4, blocks3d: 1}\n" +
         extra;
}

std::shared_ptr<models::OccupancyModel> tiny_model(const std::string& extra = "", int past = 0) {
  register_baselines();
  return models::create_model(ConfigNode::parse(tiny_yaml(extra, past), "bevfusion.yaml"),
                              models::testing::tiny_context());
}

FrameBatch tiny_batch(const models::OccupancyModel& m, int64_t B, int64_t points, uint64_t seed, int cams_n = 3) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  models::testing::make_ring(cams_n, 320, 240, &cams, &T);
  return models::synthetic_batch(m, models::testing::tiny_context(), cams, T, B, points, seed);
}

bool has_grad(const torch::nn::Module& m, const std::string& prefix) {
  for (const auto& kv : m.named_parameters())
    if (kv.key().rfind(prefix, 0) == 0 && kv.value().grad().defined() &&
        kv.value().grad().abs().sum().item<double>() > 0)
      return true;
  return false;
}

TEST(BevFusion, GridsShapesAndGradientsIntoBothBranches) {
  auto m = tiny_model();
  auto* bf = dynamic_cast<BevFusionImpl*>(m.get());
  ASSERT_NE(bf, nullptr);
  // Fused BEV at 0.2 m (16 x 16), the camera LSS at 0.1 m (32 x 32) before its stride-2 block.
  EXPECT_EQ(bf->bev_grid().nx, 16);
  EXPECT_DOUBLE_EQ(bf->bev_grid().cell_m, 0.2);
  EXPECT_EQ(bf->camera_grid().nx, 32);
  EXPECT_DOUBLE_EQ(bf->camera_grid().cell_m, 0.1);
  FrameBatch b = tiny_batch(*m, 2, 300, 5);
  m->train();
  auto out = m->forward(b);
  EXPECT_EQ(out.logits.sizes(), (std::vector<int64_t>{2, 4, 32, 32, 8}));
  EXPECT_FALSE(out.aux_loss.defined()) << "BEVFusion's LSS has no depth loss unless configured";
  out.logits.sum().backward();
  for (const char* p :
       {"image_backbone.stem", "depth_net", "camera_downsample", "pillar_net", "fuser", "decoder", "head"})
    EXPECT_TRUE(has_grad(*m, p)) << p;
  EXPECT_EQ(m->blocks(), (std::vector<std::string>{"image_backbone", "image_neck", "depth_net", "camera_downsample",
                                                   "pillar_net", "fuser", "decoder", "head"}));
  EXPECT_EQ(m->name(), "bevfusion");
  // With a 0.1 m fused BEV the LSS pools at 0.05 m (the paper configuration's 400 x 400).
  std::string y = tiny_yaml();
  auto fine = models::create_model(ConfigNode::parse(y.replace(y.find("bev_stride: 2"), 13, "bev_stride: 1"), "m.yaml"),
                                   models::testing::tiny_context());
  auto* ff = dynamic_cast<BevFusionImpl*>(fine.get());
  ASSERT_NE(ff, nullptr);
  EXPECT_EQ(ff->camera_grid().nx, 64);
  EXPECT_DOUBLE_EQ(ff->camera_grid().cell_m, 0.05);
  EXPECT_EQ(fine->forward(tiny_batch(*fine, 1, 100, 2)).logits.sizes(), (std::vector<int64_t>{1, 4, 32, 32, 8}));
}

TEST(BevFusion, BothModalitiesChangeTheOutput) {
  auto m = tiny_model();
  m->eval();
  torch::NoGradGuard ng;
  FrameBatch b = tiny_batch(*m, 1, 300, 9);
  const torch::Tensor ref = m->forward(b).logits;
  FrameBatch no_points = b;
  no_points.points = {torch::zeros({0, 4})};
  EXPECT_GT((m->forward(no_points).logits - ref).abs().max().item<double>(), 1e-6) << "the LiDAR is ignored";
  FrameBatch dark = b;
  dark.images = torch::zeros_like(b.images);
  EXPECT_GT((m->forward(dark).logits - ref).abs().max().item<double>(), 1e-6) << "the cameras are ignored";
  EXPECT_TRUE(torch::equal(m->forward(b).logits, ref)) << "not deterministic";
}

TEST(BevFusion, LidarBackboneDepthEncoderAndTemporalQueueWidenTheirInputs) {
  auto m = tiny_model(
      "  lidar_backbone: {channels: [8, 16], layers: [1, 1], strides: [1, 2], up_strides: [1, 2], up_channels: 8}\n"
      "  depth_encoder: {channels: 12, convs: 2}\n",
      1);
  EXPECT_NE(std::find(m->blocks().begin(), m->blocks().end(), "depth_encoder"), m->blocks().end());
  auto* bf = dynamic_cast<BevFusionImpl*>(m.get());
  ASSERT_NE(bf, nullptr);
  EXPECT_NE(std::find(m->blocks().begin(), m->blocks().end(), "lidar_backbone"), m->blocks().end());
  for (const auto& kv : m->named_parameters()) {
    // cat[camera 8, SECONDFPN 2 x 8] -> fuser; cat[current, 1 past] x 16 -> decoder.
    if (kv.key() == "fuser.conv.weight") {
      EXPECT_EQ(kv.value().size(1), 8 + 16);
    }
    if (kv.key() == "depth_net.weight") {
      EXPECT_EQ(kv.value().size(1), 12);  // after the two 3x3 blocks of the depth encoder
    }
    if (kv.key() == "decoder.stage0.0.conv.weight") {
      EXPECT_EQ(kv.value().size(1), 2 * 16);
    }
  }
  FrameBatch b = tiny_batch(*m, 1, 300, 3);
  b.sequence_start = torch::tensor({true});
  m->eval();
  torch::NoGradGuard ng;
  const torch::Tensor first = m->forward(b).logits;
  b.sequence_start = torch::tensor({false});
  const torch::Tensor second = m->forward(b).logits;
  EXPECT_EQ(second.sizes(), first.sizes());
}

TEST(BevFusion, DepthLossWhenConfigured) {
  std::string y = tiny_yaml();
  y.replace(y.find("bins: 12"), 8, "bins: 12, loss_weight: 0.5");
  register_baselines();
  auto m = models::create_model(ConfigNode::parse(y, "m.yaml"), models::testing::tiny_context());
  FrameBatch b = tiny_batch(*m, 1, 400, 7);
  m->train();
  auto out = m->forward(b);
  ASSERT_TRUE(out.aux_loss.defined());
  EXPECT_GT(out.aux_loss.item<double>(), 0);
  m->eval();
  EXPECT_FALSE(m->forward(b).aux_loss.defined());
}

TEST(BevFusion, ConfigErrorsNameTheKey) {
  register_baselines();
  auto expect_error = [](const std::string& yaml, const std::string& needle) {
    models::testing::expect_config_error(yaml, needle, models::testing::tiny_context());
  };
  expect_error(tiny_yaml("  modality: camera\n"), "network.modality");
  expect_error(tiny_yaml("", 4), "network.past_frames");
  expect_error(tiny_yaml("  camera_downsample: 3\n"), "network.camera_downsample");
  std::string y = tiny_yaml();
  expect_error(y.replace(y.find("up_strides: [1, 2], up_channels: 16"), 18, "up_strides: [1, 1]"),
               "network.decoder.up_strides");
  expect_error(tiny_yaml("  lidar_backbone: {channels: [8], layers: [1, 1], strides: [1], up_strides: [1]}\n"),
               "network.lidar_backbone");
  expect_error(tiny_yaml("  fuser_channels: 3\n"), "fuser_channels");
}

TEST(BevFusion, OverfitsTwoFrames) {
  auto m = tiny_model();
  std::vector<FrameBatch> frames;
  std::vector<torch::Tensor> targets;
  torch::manual_seed(11);
  for (int f = 0; f < 2; ++f) {
    torch::Tensor lab = torch::zeros({1, 32, 32, 8}, torch::kLong);
    lab.narrow(3, 0, 2).fill_(1);
    lab.narrow(1, 8 + 8 * f, 8).narrow(2, 4, 10).narrow(3, 2, 4).fill_(2 + f);
    FrameBatch b = tiny_batch(*m, 1, 200, 100 + f, 2);
    b.sequence_start = torch::tensor({f == 0});
    frames.push_back(b);
    targets.push_back(lab);
  }
  const models::testing::OverfitResult r = models::testing::overfit(*m, frames, targets, 120, 4);
  EXPECT_LT(r.last_loss, 0.5 * r.first_loss) << "first " << r.first_loss << " last " << r.last_loss;
  EXPECT_GT(r.miou, 0.5);
}

}  // namespace
}  // namespace hocc::baselines
