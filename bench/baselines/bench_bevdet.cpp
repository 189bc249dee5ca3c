// BEVDet4D-style small baseline on CPU: training step and inference latency per frame, on the
// synthetic 6-camera batch of bench_models (960 x 768 rig, home classes, 200 x 200 x 24 grid), so
// the two benchmarks compare. Results: results/models/.
//
//   bench_baselines --benchmark_repetitions=3 --benchmark_out=results/models/bench_bevdet_quiet.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <cmath>

#include "baselines/bevdet.h"
#include "bench/common/head_ring.h"
#include "core/runtime.h"
#include "models/losses.h"

namespace hocc::baselines {
namespace {

models::ModelContext home_context() {
  models::ModelContext ctx;
  ctx.grid = GridSpec::humanoid();
  ctx.num_classes = 14;
  return ctx;
}


std::shared_ptr<models::OccupancyModel> load_small() {
  register_baselines();
  return models::load_model(std::string(HOCC_SOURCE_DIR) + "/configs/models/bevdet_small.yaml", home_context());
}

void BM_BevDetSmallTrainStep(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  bench::head_ring(&cams, &T);
  models::FrameBatch b = models::synthetic_batch(*m, home_context(), cams, T, 1, 10, 1);
  b.sequence_start = torch::zeros({1}, torch::kBool);
  torch::Tensor labels = torch::randint(0, 14, {1, 100, 100, 12});
  torch::optim::AdamW opt(m->parameters(), torch::optim::AdamWOptions(2e-4));
  models::LossConfig lc;
  m->train();
  for (auto _ : state) {
    opt.zero_grad();
    models::LossTerms t = models::occupancy_loss(m->forward(b).logits, labels, lc, 0, 255);
    t.total.backward();
    opt.step();
  }
  state.counters["threads"] = torch::get_num_threads();
  state.counters["params_M"] = double(models::count_parameters(*m)) / 1e6;
}
BENCHMARK(BM_BevDetSmallTrainStep)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime()->UseRealTime();

void BM_BevDetSmallInference(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  bench::head_ring(&cams, &T);
  models::FrameBatch b = models::synthetic_batch(*m, home_context(), cams, T, 1, 10, 2);
  b.sequence_start = torch::zeros({1}, torch::kBool);
  m->eval();
  torch::NoGradGuard ng;
  m->forward(b);  // fills the history queue
  for (auto _ : state) benchmark::DoNotOptimize(m->forward(b).logits.data_ptr());
  state.counters["threads"] = torch::get_num_threads();
}
BENCHMARK(BM_BevDetSmallInference)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace hocc::baselines
