// CPU time of the small benchmarks is the whole process (all torch threads), wall time is real.
// HumanoidOcc speed on CPU: small-config training step and inference latency per frame, paper-config
// inference latency per frame (run once: it is slow), the undistortion remap of the image-input
// ablation, and the parameter / GFLOP table as counters. Results: results/models/.
//
//   bench_models --benchmark_repetitions=3 --benchmark_out=results/models/bench.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>

#include "bench/common/model_bench.h"
#include "core/config.h"
#include "core/runtime.h"
#include "models/humanoidocc.h"
#include "models/losses.h"
#include "models/undistort.h"
#include "common/paths.h"

namespace hocc::models {
namespace {

using bench::home_context;

std::shared_ptr<OccupancyModel> load(const std::string& name) {
  return load_model(hocc::test::source_dir() + "/configs/models/" + name, home_context());
}

void report_info(benchmark::State& state, const char* config, OccupancyModel& m, const FrameBatch& b) {
  auto info = model_info(m, b);
  // The per-block table (what `hocc model-info` prints) goes to stderr for results/models/.
  std::fprintf(stderr, "%s\n%s", config, format_model_info(info).c_str());
  double gflops = 0;
  for (const auto& i : info) gflops += i.gflops;
  state.counters["params_M"] = double(count_parameters(m)) / 1e6;
  state.counters["GFLOPs_fwd"] = gflops;
}

void BM_SmallTrainStep(benchmark::State& state) {
  init_runtime();
  auto m = load("humanoidocc_small.yaml");
  const FrameBatch b = bench::ring_batch(*m, 20000, 1);
  bench::run_train_steps(state, *m, b);
  report_info(state, "humanoidocc_small.yaml", *m, b);
}
BENCHMARK(BM_SmallTrainStep)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime()->UseRealTime();

void BM_SmallInference(benchmark::State& state) {
  init_runtime();
  auto m = load("humanoidocc_small.yaml");
  bench::run_inference(state, *m, bench::ring_batch(*m, 20000, 2));
}
BENCHMARK(BM_SmallInference)->Unit(benchmark::kMillisecond)->Iterations(10)->MeasureProcessCPUTime()->UseRealTime();

void BM_PaperInference(benchmark::State& state) {
  init_runtime();
  auto m = load("humanoidocc_paper.yaml");
  const FrameBatch b = bench::ring_batch(*m, 60000, 3);
  bench::run_inference(state, *m, b);
  report_info(state, "humanoidocc_paper.yaml", *m, b);
}
// One frame per repetition (it is slow): run with --benchmark_repetitions for a median.
BENCHMARK(BM_PaperInference)->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

void BM_UndistortRemap960x768(benchmark::State& state) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  bench::head_ring(&cams, &T);
  ImageUndistorter u(cams[0]);
  cv::Mat img(768, 960, CV_8UC3, cv::Scalar(10, 20, 30));
  for (auto _ : state) benchmark::DoNotOptimize(u.apply(img).data);
}
BENCHMARK(BM_UndistortRemap960x768)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hocc::models
