// BEVDet4D-style small baseline on CPU: training step and inference latency per frame, on the
// synthetic 6-camera batch of bench_models (bench/common/model_bench.h), so the two
// compare. Results: results/models/.
//
//   bench_baselines --benchmark_repetitions=3 --benchmark_out=results/models/bench_bevdet_quiet.json
//   --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include "baselines/baselines.h"
#include "baselines/bevdet.h"
#include "bench/common/model_bench.h"
#include "core/runtime.h"

namespace hocc::baselines {
namespace {

std::shared_ptr<models::OccupancyModel> load_small() {
  register_baselines();
  return models::load_model(std::string(HOCC_SOURCE_DIR) + "/configs/models/bevdet_small.yaml", bench::home_context());
}

void BM_BevDetSmallTrainStep(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  bench::run_train_steps(state, *m, bench::ring_batch(*m, 10, 1));
  state.counters["params_M"] = double(models::count_parameters(*m)) / 1e6;
}
BENCHMARK(BM_BevDetSmallTrainStep)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_BevDetSmallInference(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  bench::run_inference(state, *m, bench::ring_batch(*m, 10, 2));
}
BENCHMARK(BM_BevDetSmallInference)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace hocc::baselines
