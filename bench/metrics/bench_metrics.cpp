// Speed of the metrics on the Occ3D reference sample (200x200x16, 8 origins, 224,640 rays):
//   BM_RayCastReferencePort  - plain single-threaded port of the dvr kernel, one grid
//   BM_RayIoUReferencePort   - the reference port on GT and pred + tallies (one sample)
//   BM_RayCastFastOneGrid/threads/simd - fast exact path, one grid
//   BM_RayIoUFast/threads/simd - fast exact path (two grids in one traversal, early exit) + tallies;
//                              simd = 0: scalar traversal, 1: AVX2 kernel (8 rays in flight),
//                              2: AVX-512 kernel (16 rays in flight; = AVX2 where unsupported)
// Fast-path benchmarks measure process CPU time (all threads) next to wall time.
//   BM_MIoUCamera            - confusion-matrix update with the camera mask (one sample)
// Inputs: sample 1 of tests/data/reference/metrics/rayiou_occ3d_full (T = 8) and of miou_occ3d_full.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/npz.h"
#include "metrics/confusion.h"
#include "metrics/ray_cast.h"
#include "metrics/ray_iou.h"
#include "common/paths.h"

using namespace hocc;
using namespace hocc::metrics;

namespace {

struct RaySample {
  std::vector<uint8_t> gt, pred;
  std::vector<Eigen::Vector3d> origins;
  GridSpec grid = GridSpec::occ3d();
  RayPattern pattern = RayPattern::sparseocc();
};

std::vector<uint8_t> slice(const NpyArray& a, size_t s) {
  const size_t per = a.num_elements() / a.shape[0];
  const uint8_t* d = a.data<uint8_t>();
  return std::vector<uint8_t>(d + s * per, d + (s + 1) * per);
}

const RaySample& ray_sample() {
  static const RaySample s = [] {
    RaySample r;
    const auto dir = std::filesystem::path(hocc::test::reference_dir()) / "metrics" / "rayiou_occ3d_full";
    const Npz in = read_npz(dir / "inputs.npz");
    r.gt = slice(in.at("sem_gt"), 1);
    r.pred = slice(in.at("sem_pred"), 1);
    const auto v = in.at("origins_1").to_vector<double>();
    for (size_t t = 0; t < v.size() / 3; ++t) r.origins.emplace_back(v[3 * t], v[3 * t + 1], v[3 * t + 2]);
    return r;
  }();
  return s;
}

void set_counters(benchmark::State& st, double rays_per_iter) {
  st.counters["rays_per_s"] = benchmark::Counter(rays_per_iter, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["rays"] = rays_per_iter;
}

void BM_RayCastReferencePort(benchmark::State& st) {
  const auto& s = ray_sample();
  for (auto _ : st) {
    auto h = cast_rays_reference(s.grid, s.gt.data(), 17, s.origins, s.pattern);
    benchmark::DoNotOptimize(h.data());
  }
  set_counters(st, double(s.origins.size() * s.pattern.dirs.size()));
}
BENCHMARK(BM_RayCastReferencePort)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RayIoUReferencePort(benchmark::State& st) {
  const auto& s = ray_sample();
  for (auto _ : st) {
    RayTally tally(18, 17, {1, 2, 4});
    auto hg = cast_rays_reference(s.grid, s.gt.data(), 17, s.origins, s.pattern);
    auto hp = cast_rays_reference(s.grid, s.pred.data(), 17, s.origins, s.pattern);
    tally.update(hg.data(), hp.data(), hg.size());
    benchmark::DoNotOptimize(tally.rows());
  }
  set_counters(st, 2.0 * double(s.origins.size() * s.pattern.dirs.size()));
}
BENCHMARK(BM_RayIoUReferencePort)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RayCastFastOneGrid(benchmark::State& st) {
  const auto& s = ray_sample();
  RayCastOptions opt;
  opt.threads = static_cast<int>(st.range(0));
  opt.simd = st.range(1) != 0;
  opt.avx512 = st.range(1) == 2;
  for (auto _ : st) {
    auto h = cast_rays(s.grid, s.gt.data(), 17, s.origins, s.pattern, opt);
    benchmark::DoNotOptimize(h.data());
  }
  set_counters(st, double(s.origins.size() * s.pattern.dirs.size()));
}
BENCHMARK(BM_RayCastFastOneGrid)
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->ArgNames({"threads", "simd"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_RayIoUFast(benchmark::State& st) {
  const auto& s = ray_sample();
  RayCastOptions opt;
  opt.threads = static_cast<int>(st.range(0));
  opt.simd = st.range(1) != 0;
  opt.avx512 = st.range(1) == 2;
  std::vector<RayHit> hg, hp;
  for (auto _ : st) {
    RayTally tally(18, 17, {1, 2, 4});
    cast_rays_pair(s.grid, s.gt.data(), s.pred.data(), 17, s.origins, s.pattern, opt, hg, hp);
    tally.update(hg.data(), hp.data(), hg.size());
    benchmark::DoNotOptimize(tally.rows());
  }
  set_counters(st, 2.0 * double(s.origins.size() * s.pattern.dirs.size()));
}
BENCHMARK(BM_RayIoUFast)
    ->ArgsProduct({{1, 2}, {0, 1, 2}})
    ->ArgNames({"threads", "simd"})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

void BM_MIoUCamera(benchmark::State& st) {
  static const auto in =
      read_npz(std::filesystem::path(hocc::test::reference_dir()) / "metrics" / "miou_occ3d_full" / "inputs.npz");
  const auto g = slice(in.at("sem_gt"), 0), p = slice(in.at("sem_pred"), 0), mc = slice(in.at("mask_camera"), 0);
  for (auto _ : st) {
    ConfusionAccumulator acc(18, 17);
    acc.update(g.data(), p.data(), mc.data(), nullptr, g.size(), MaskPolicy::kCamera);
    benchmark::DoNotOptimize(acc.total());
  }
  st.counters["voxels_per_s"] = benchmark::Counter(double(g.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MIoUCamera)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
