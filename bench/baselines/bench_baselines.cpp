// The small baselines on CPU: training step and inference latency per frame, on the synthetic
// 6-camera batch of bench_models (bench/common/model_bench.h), so that they compare with
// HumanoidOcc small. Results: results/models/.
//
//   bench_baselines --benchmark_repetitions=3 --benchmark_out=results/models/bench_baselines.json
//   --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include "baselines/baselines.h"
#include "bench/common/model_bench.h"

namespace {

// Camera-only models get a token sweep (10 points); BEVFusion the LiDAR sweep of bench_models.
const bool registered = [] {
  using hocc::bench::register_model_benchmarks;
  register_model_benchmarks("BevDetSmall", "bevdet_small.yaml", 10, 10, hocc::baselines::register_baselines);
  register_model_benchmarks("FbOccSmall", "fbocc_small.yaml", 10, 5, hocc::baselines::register_baselines);
  register_model_benchmarks("BevFusionSmall", "bevfusion_small.yaml", 20000, 10, hocc::baselines::register_baselines);
  return true;
}();

}  // namespace
