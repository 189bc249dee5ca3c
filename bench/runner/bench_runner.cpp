// Runner speed on real frames of a dataset (the quick home dataset): decoding a frame through the
// loader, one small-config training step (forward + loss + backward + clip + AdamW, history on)
// and inference per frame (forward + upsample + argmax, history cached). 2 cores.
//
//   HOCC_BENCH_DATASET=DIR bench_runner --benchmark_out=results/runner/bench.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "core/config.h"
#include "core/runtime.h"
#include "eval/runner/frames.h"
#include "eval/runner/runner.h"
#include "models/losses.h"
#include "common/paths.h"

namespace hocc::runner {
namespace {

struct Setup {
  std::unique_ptr<Dataset> ds;
  models::ModelContext ctx;
  std::shared_ptr<models::OccupancyModel> model;
  std::unique_ptr<FrameLoader> loader;
  TrainSettings ts;
  models::LossConfig lc;
};

bool setup(benchmark::State& state, Setup* s) {
  init_runtime();
  const char* d = std::getenv("HOCC_BENCH_DATASET");
  if (!d) {
    state.SkipWithError("set HOCC_BENCH_DATASET to an annotated dataset (hocc simulate + hocc annotate)");
    return false;
  }
  s->ds = std::make_unique<Dataset>(Dataset::open(d));
  s->ctx = {s->ds->grid(), s->ds->classes().num_ids(), s->ds->classes().free_id, s->ds->classes().ignore_id};
  const std::string cfg = hocc::test::source_dir() + "/configs/models/humanoidocc_small.yaml";
  const ConfigNode root = ConfigNode::load_file(cfg);
  s->model = models::create_model(root, s->ctx);
  if (root.has("train")) s->ts = TrainSettings::from_config(root.child("train"));
  if (root.has("loss")) s->lc = models::LossConfig::from_config(root.child("loss"));
  LoaderOptions lo;
  lo.image_size = s->model->image_size();
  lo.undistort_images = s->model->undistorted_input();
  lo.output_stride = s->model->output_stride();
  lo.label_mask = s->ts.label_mask;
  s->loader = std::make_unique<FrameLoader>(*s->ds, s->ds->split("train"), lo);
  return true;
}

void BM_LoadFrame(benchmark::State& state) {
  Setup s;
  if (!setup(state, &s)) return;
  int f = 0;
  for (auto _ : state) benchmark::DoNotOptimize(s.loader->load(0, f++ % 8).points.data_ptr());
  state.counters["points"] = double(s.loader->load(0, 0).points.size(0));
}
BENCHMARK(BM_LoadFrame)->Unit(benchmark::kMillisecond)->Iterations(8);

void BM_SmallTrainStep(benchmark::State& state) {
  Setup s;
  if (!setup(state, &s)) return;
  std::vector<FrameSample> frames;
  for (int f = 0; f < 8; ++f) frames.push_back(s.loader->load(0, f));
  torch::optim::AdamW opt(s.model->parameters(), torch::optim::AdamWOptions(s.ts.lr).weight_decay(s.ts.weight_decay));
  s.model->train();
  s.model->set_history_enabled(true);
  size_t f = 0;
  for (auto _ : state) {
    const FrameSample& x = frames[f % frames.size()];
    const auto b = s.loader->collate({x}, {f % frames.size() == 0});
    opt.zero_grad();
    const auto t = models::occupancy_loss(s.model->forward(b).logits, FrameLoader::targets({x}), s.lc, s.ctx.free_id,
                                          s.ctx.ignore_id);
    t.total.backward();
    torch::nn::utils::clip_grad_norm_(s.model->parameters(), s.ts.grad_clip > 0 ? s.ts.grad_clip : 1e9);
    opt.step();
    ++f;
  }
  state.counters["threads"] = torch::get_num_threads();
  state.counters["points"] = double(frames[0].points.size(0));
}
BENCHMARK(BM_SmallTrainStep)->Unit(benchmark::kMillisecond)->Iterations(12);

void BM_SmallInferencePerFrame(benchmark::State& state) {
  Setup s;
  if (!setup(state, &s)) return;
  std::vector<FrameSample> frames;
  for (int f = 0; f < 8; ++f) frames.push_back(s.loader->load(0, f));
  s.model->eval();
  torch::NoGradGuard ng;
  const int64_t st = s.model->output_stride();
  s.model->forward(s.loader->collate({frames[0]}, {true}));  // fills the history
  size_t f = 1;
  for (auto _ : state) {
    const auto b = s.loader->collate({frames[f % frames.size()]}, {false});
    const auto logits = s.model->forward(b).logits;
    benchmark::DoNotOptimize(labels_from_logits(logits, st).data_ptr());
    ++f;
  }
  state.counters["threads"] = torch::get_num_threads();
}
BENCHMARK(BM_SmallInferencePerFrame)->Unit(benchmark::kMillisecond)->Iterations(16);

// The MODELS.md recipe on the dataset grid (upsample the logits, then argmax) against the runner's
// argmax-then-repeat (identical labels): what hocc predict saves per frame.
void BM_UpsampleThenArgmax(benchmark::State& state) {
  torch::manual_seed(0);
  const torch::Tensor logits = torch::randn({1, 14, 100, 100, 12});
  for (auto _ : state)
    benchmark::DoNotOptimize(models::upsample_logits(logits, 2).argmax(1).to(torch::kUInt8).data_ptr());
}
BENCHMARK(BM_UpsampleThenArgmax)->Unit(benchmark::kMillisecond)->Iterations(8);

void BM_ArgmaxThenRepeat(benchmark::State& state) {
  torch::manual_seed(0);
  const torch::Tensor logits = torch::randn({1, 14, 100, 100, 12});
  for (auto _ : state) benchmark::DoNotOptimize(labels_from_logits(logits, 2).data_ptr());
}
BENCHMARK(BM_ArgmaxThenRepeat)->Unit(benchmark::kMillisecond)->Iterations(8);

}  // namespace
}  // namespace hocc::runner
