// train.init_from (eval/runner/init_from.h): the tensors of another run that match by name and
// shape are copied, the rest keep their initialisation, geometry buffers stay the model's own, and
// a folder that is not a finished run is one error naming the key.
#include <gtest/gtest.h>

#include "baselines/baselines.h"
#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/hash.h"
#include "eval/runner/init_from.h"
#include "models/test_util.h"

namespace fs = std::filesystem;

namespace hocc::runner {
namespace {

// A tiny BEVDet; `past` frames change the BEV encoder's input width, `min_m` the depth bins.
std::string tiny_bevdet(int past, double min_m, int seed) {
  return "model: bevdet\nseed: " + std::to_string(seed) + "\nnetwork:\n  past_frames: " + std::to_string(past) +
         "\n  image_size: [64, 48]\n  output_stride: 2\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  depth: {min_m: " +
         std::to_string(min_m) +
         ", max_m: 2.5, bins: 12}\n  context_channels: 8\n"
         "  bev_encoder: {channels: [8, 16, 16], blocks: [1, 1, 1], neck_mid: 16, out_channels: 16}\n"
         "  head: {height_channels: 4, blocks3d: 1}\n";
}

std::shared_ptr<models::OccupancyModel> make(const std::string& yaml) {
  baselines::register_baselines();
  return models::create_model(ConfigNode::parse(yaml, "model.yaml"), models::testing::tiny_context());
}

std::map<std::string, torch::Tensor> tensors_of(torch::nn::Module& m) {
  std::map<std::string, torch::Tensor> t;
  for (const auto& p : m.named_parameters()) t[p.key()] = p.value().clone();
  for (const auto& b : m.named_buffers()) t[b.key()] = b.value().clone();
  return t;
}

bool starts_with(const std::string& s, const std::string& p) { return s.compare(0, p.size(), p) == 0; }

TEST(InitFrom, CopiesWhatMatchesByNameAndShapeAndKeepsTheRest) {
  test::TempDir tmp("init_from");
  // The source run: T = 1, its own seed and depth range, BatchNorm statistics moved off their
  // initial values by one forward in training mode.
  const fs::path run = tmp.dir / "source";
  fs::create_directories(run);
  const std::string src_yaml = tiny_bevdet(0, 0.3, 11);
  write_file_atomically(run / "config.yaml", src_yaml);
  auto src = make(src_yaml);
  {
    torch::NoGradGuard g;
    for (auto& p : src->parameters()) p.add_(0.5);  // far from any initialisation
  }
  for (auto& b : src->named_buffers())
    if (b.key().find("running_mean") != std::string::npos) b.value().fill_(0.25);
  torch::save(std::static_pointer_cast<torch::nn::Module>(src), (run / "model.pt").string());
  const auto from = tensors_of(*src);

  // The model being trained: T = 2 (a wider BEV encoder input), another seed and depth range.
  auto dst = make(tiny_bevdet(1, 0.1, 3));
  const auto before = tensors_of(*dst);
  const InitFromReport r = init_from_run(*dst, run, models::testing::tiny_context(), "model.yaml: train.init_from");
  const auto after = tensors_of(*dst);

  int64_t copied = 0, kept = 0;
  for (const auto& [name, t] : after) {
    const bool image =
        starts_with(name, "image_backbone.") || starts_with(name, "image_neck.") || starts_with(name, "depth_net.");
    if (name == "depth_bins") {
      EXPECT_TRUE(torch::equal(t, before.at(name))) << "the depth bins are the model's own geometry";
      continue;
    }
    if (image) {  // same shapes in both models: the source's values
      EXPECT_TRUE(torch::equal(t, from.at(name))) << name;
      ++copied;
    } else if (from.count(name) && !from.at(name).sizes().equals(t.sizes())) {
      EXPECT_TRUE(torch::equal(t, before.at(name))) << name << " has another shape and keeps its initialisation";
      ++kept;
    }
  }
  EXPECT_GT(copied, 10);
  EXPECT_GT(kept, 0) << "the BEV encoder's first convolution differs in width";
  EXPECT_GE(r.copied, copied);
  EXPECT_LT(r.copied, r.tensors);
  EXPECT_LT(r.elements, r.total_elements);
  EXPECT_NE(std::find(r.kept.begin(), r.kept.end(), "bev_encoder"), r.kept.end());
  EXPECT_EQ(std::find(r.kept.begin(), r.kept.end(), "image_backbone"), r.kept.end());
  EXPECT_EQ(r.weights_hash.size(), 16u);
  EXPECT_EQ(r.weights_hash, fnv1a_hex(read_file(run / "model.pt")));

  // init_blocks: only the named blocks are copied; the head, which matches in shape, keeps its own
  // initialisation (a pretraining without occupancy losses never trained it).
  auto part = make(tiny_bevdet(1, 0.1, 3));
  const InitFromReport rp = init_from_run(*part, run, models::testing::tiny_context(), "k",
                                          {"image_backbone", "image_neck", "depth_net"}, "m.yaml: train.init_blocks");
  int64_t head = 0;
  for (const auto& [name, t] : tensors_of(*part)) {
    if (starts_with(name, "depth_net.")) {
      EXPECT_TRUE(torch::equal(t, from.at(name))) << name;
    }
    if (starts_with(name, "head.") && from.count(name) && from.at(name).sizes().equals(t.sizes())) {
      EXPECT_TRUE(torch::equal(t, before.at(name))) << name << " is not in init_blocks";
      ++head;
    }
  }
  EXPECT_GT(head, 0);
  EXPECT_LT(rp.copied, r.copied);
  EXPECT_NE(std::find(rp.kept.begin(), rp.kept.end(), "head"), rp.kept.end());
  const std::string e = test::error_of([&] {
    init_from_run(*part, run, models::testing::tiny_context(), "k", {"image_backbone", "imgae_neck"},
                  "m.yaml: train.init_blocks");
  });
  EXPECT_NE(e.find("m.yaml: train.init_blocks"), std::string::npos) << e;
  EXPECT_NE(e.find("'imgae_neck'"), std::string::npos) << e;
}

TEST(InitFrom, AFolderThatIsNotAFinishedRunIsOneErrorNamingTheKey) {
  test::TempDir tmp("init_from_err");
  auto dst = make(tiny_bevdet(1, 0.1, 3));
  const std::string key = "model.yaml: train.init_from";
  std::string e =
      test::error_of([&] { init_from_run(*dst, tmp.dir / "nosuch", models::testing::tiny_context(), key); });
  EXPECT_NE(e.find(key), std::string::npos) << e;
  EXPECT_NE(e.find("not a training run"), std::string::npos) << e;
  // A run that has not got to its first checkpoint (config.yaml alone).
  const fs::path run = tmp.dir / "ref";
  fs::create_directories(run);
  const std::string ref = "model: prior\nseed: 0\nnetwork: {}\n";
  write_file_atomically(run / "config.yaml", ref);
  e = test::error_of([&] { init_from_run(*dst, run, models::testing::tiny_context(), key); });
  EXPECT_NE(e.find(key), std::string::npos) << e;
  EXPECT_NE(e.find("neither model.pt nor checkpoint.pt"), std::string::npos) << e;
  // A run of another family: nothing matches.
  auto prior = make(ref);
  torch::save(std::static_pointer_cast<torch::nn::Module>(prior), (run / "model.pt").string());
  e = test::error_of([&] { init_from_run(*dst, run, models::testing::tiny_context(), key); });
  EXPECT_NE(e.find("no tensor"), std::string::npos) << e;
  // Weights that do not fit their own config.
  write_file_atomically(run / "config.yaml", tiny_bevdet(0, 0.3, 1));
  e = test::error_of([&] { init_from_run(*dst, run, models::testing::tiny_context(), key); });
  EXPECT_NE(e.find("cannot be loaded"), std::string::npos) << e;
}

}  // namespace
}  // namespace hocc::runner
