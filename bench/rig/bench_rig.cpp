// Speed of `hocc rig-coverage` (data/rig/coverage.h; the budget: one rig in one body pose
// within 10 s on 2 cores): the report's head rig (6 cameras 960 x 768, a 40-beam LiDAR at 0.2 deg)
// on the humanoid grid 200 x 200 x 24 over a flat floor. BM_RigCoverage/<poses>: the bare rig alone
// (1) and with the carried box (2: the bare rig is always measured as the lost shares' reference);
// BM_CameraOverlaps: the neighbouring cameras' overlaps alone.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "core/rig.h"
#include "data/rig/coverage.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

const Rig& head_rig() {
  static const Rig rig = Rig::load(fs::path(hocc::test::source_dir()) / "configs/rig/humanoid_head.yaml");
  return rig;
}

void BM_RigCoverage(benchmark::State& state) {
  const std::vector<rig::BodyPose> poses =
      state.range(0) == 1 ? std::vector<rig::BodyPose>{} : rig::select_poses(sim::EgoBodyParams{}, {"carry"});
  const rig::CoverageWorld world = rig::CoverageWorld::flat_floor(1.45);
  rig::CoverageOptions opt;
  opt.threads = 2;
  for (auto _ : state) {
    const rig::RigCoverage rc = rig::measure_rig_coverage(head_rig(), poses, world, opt);
    benchmark::DoNotOptimize(rc.poses.back().grid_camera);
  }
  state.counters["poses"] = double(state.range(0));
}
BENCHMARK(BM_RigCoverage)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_CameraOverlaps(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(rig::camera_overlaps(head_rig()).size());
}
BENCHMARK(BM_CameraOverlaps)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
