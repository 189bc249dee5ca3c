// FB-OCC-style small baseline on CPU: training step and inference latency per frame, on the
// synthetic 6-camera batch of bench_models (bench/common/model_bench.h), as bench_bevdet.
//
//   bench_baselines --benchmark_filter=FbOcc --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include "baselines/baselines.h"
#include "bench/common/model_bench.h"
#include "core/runtime.h"

namespace hocc::baselines {
namespace {

std::shared_ptr<models::OccupancyModel> load_small() {
  register_baselines();
  return models::load_model(std::string(HOCC_SOURCE_DIR) + "/configs/models/fbocc_small.yaml", bench::home_context());
}

void BM_FbOccSmallTrainStep(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  bench::run_train_steps(state, *m, bench::ring_batch(*m, 10, 1));
  state.counters["params_M"] = double(models::count_parameters(*m)) / 1e6;
}
BENCHMARK(BM_FbOccSmallTrainStep)->Unit(benchmark::kMillisecond)->Iterations(5)->MeasureProcessCPUTime()->UseRealTime();

void BM_FbOccSmallInference(benchmark::State& state) {
  init_runtime();
  auto m = load_small();
  bench::run_inference(state, *m, bench::ring_batch(*m, 10, 2));
}
BENCHMARK(BM_FbOccSmallInference)->Unit(benchmark::kMillisecond)->Iterations(5)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace hocc::baselines
