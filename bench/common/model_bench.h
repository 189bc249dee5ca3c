// What the network benchmarks share, so that bench_models and bench_baselines measure on the same
// inputs the same way: the synthetic head rig (6 cameras of 960 x 768 every 60 degrees,
// alternating rational and Kannala-Brandt distortion, like the report's rig), the home-class
// context on the humanoid grid, and the training-step and inference loops.
#pragma once

#include <benchmark/benchmark.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/runtime.h"
#include "core/transform.h"
#include "models/losses.h"
#include "models/model.h"
#include "common/paths.h"

namespace hocc::bench {

/// Appends the 6 cameras and their T_ego_from_cam (OpenCV optical frame -> ego, metres).
inline void head_ring(std::vector<CameraModel>* cams, std::vector<Transform>* T) {
  for (int i = 0; i < 6; ++i) {
    CameraModel c;
    c.type = i % 2 ? CameraModel::Type::kKannalaBrandt : CameraModel::Type::kRational;
    c.width = 960;
    c.height = 768;
    c.fx = c.fy = 420;
    c.cx = 479.5;
    c.cy = 383.5;
    c.dist.fill(0);
    if (i % 2) c.dist = {-0.02, 0.004, -0.001, 0.0002, 0, 0, 0, 0};
    else c.dist = {-0.3, 0.09, 0.001, -0.0005, -0.01, 0.05, 0, 0};
    c.max_theta_rad = 1.1;
    cams->push_back(c);
    Eigen::Matrix3d body_from_optical;
    body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    Transform t = Transform::Identity();
    const double yaw = M_PI / 3 * i;
    t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * body_from_optical;
    t.translation() = Eigen::Vector3d(0.06 * std::cos(yaw), 0.06 * std::sin(yaw), 0.1);
    T->push_back(t);
  }
}

/// 14 home classes on the humanoid grid (200 x 200 x 24 at 0.1 m).
inline models::ModelContext home_context() {
  models::ModelContext ctx;
  ctx.grid = GridSpec::humanoid();
  ctx.num_classes = 14;
  return ctx;
}

/// One synthetic frame for `m` on the head ring with `points` LiDAR points, mid-sequence.
inline models::FrameBatch ring_batch(const models::OccupancyModel& m, int64_t points, uint64_t seed) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  head_ring(&cams, &T);
  models::FrameBatch b = models::synthetic_batch(m, home_context(), cams, T, 1, points, seed);
  b.sequence_start = torch::zeros({1}, torch::kBool);
  return b;
}

/// Times training steps (forward + loss on random labels of the model's output grid + backward
/// + AdamW) on one batch.
inline void run_train_steps(benchmark::State& state, models::OccupancyModel& m, const models::FrameBatch& b) {
  const auto dims = m.output_grid().dims;
  torch::Tensor labels = torch::randint(0, 14, {1, int64_t(dims.x()), int64_t(dims.y()), int64_t(dims.z())});
  torch::optim::AdamW opt(m.parameters(), torch::optim::AdamWOptions(2e-4));
  models::LossConfig lc;
  m.train();
  for (auto _ : state) {
    opt.zero_grad();
    models::LossTerms t = models::occupancy_loss(m.forward(b).logits, labels, lc, 0, 255);
    t.total.backward();
    opt.step();
  }
  state.counters["threads"] = torch::get_num_threads();
}

/// Times inference per frame: eval mode, no gradients, after one untimed forward that warms up
/// the allocator and oneDNN and fills the history queue (per-frame cost with the queue cached).
inline void run_inference(benchmark::State& state, models::OccupancyModel& m, const models::FrameBatch& b) {
  m.eval();
  torch::NoGradGuard ng;
  m.forward(b);
  for (auto _ : state) benchmark::DoNotOptimize(m.forward(b).logits.data_ptr());
  state.counters["threads"] = torch::get_num_threads();
}

/// Registers BM_<name>TrainStep and BM_<name>Inference for the model config
/// configs/models/<config> on the head ring with `points` LiDAR points, `iterations` each (CPU
/// time of the whole process, real time). `setup` runs before the model is loaded (registration of
/// the model factories, say).
inline void register_model_benchmarks(const std::string& name, const std::string& config, int64_t points,
                                      int iterations, const std::function<void()>& setup) {
  auto load = [=] {
    init_runtime();
    setup();
    return models::load_model(hocc::test::source_dir() + "/configs/models/" + config, home_context());
  };
  benchmark::RegisterBenchmark(("BM_" + name + "TrainStep").c_str(),
                               [=](benchmark::State& state) {
                                 auto m = load();
                                 run_train_steps(state, *m, ring_batch(*m, points, 1));
                                 state.counters["params_M"] = double(models::count_parameters(*m)) / 1e6;
                               })
      ->Unit(benchmark::kMillisecond)
      ->Iterations(iterations)
      ->MeasureProcessCPUTime()
      ->UseRealTime();
  benchmark::RegisterBenchmark(("BM_" + name + "Inference").c_str(),
                               [=](benchmark::State& state) {
                                 auto m = load();
                                 run_inference(state, *m, ring_batch(*m, points, 2));
                               })
      ->Unit(benchmark::kMillisecond)
      ->Iterations(iterations)
      ->MeasureProcessCPUTime()
      ->UseRealTime();
}

}  // namespace hocc::bench
