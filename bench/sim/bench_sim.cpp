// Simulator speed: one frame (6 camera images + one LiDAR sweep + boxes + image encoding) of the
// home scene, at the paper's 960 x 768 and at the quick profile's 240 x 192.
// Time is wall time; CPU is the whole process (both threads), so on an otherwise idle 2-core
// machine a frame takes about CPU / 2 of wall time. Counters give the per-frame breakdown in
// thread-seconds (summed over both threads): camera ray casting (primary, glass and shadow rays),
// shading, LiDAR casting, LiDAR post-processing, dynamic BVH (with the robot's own body: its key
// frames too); encode_s is wall time. The *Body variants turn ego_body on (carrying a box, the
// most triangles and the most hits; *BodyNoBox: arms only) and also encode the six self-masks.
// Carrying a box changes the walk (its clearance grows to the box's reach), so a carrying frame is
// seen from another place than the plain one: *CarryWalk renders that same walk without the body,
// and the body's cost is Body / CarryWalk (carrying) and BodyNoBox / plain (arms only, same walk).
// Run with --benchmark_repetitions and random interleaving to compare them under the same load.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/imgcodecs.hpp>

#include "core/parallel.h"
#include "data/sim/simulator.h"
#include "common/paths.h"

using namespace hocc;
using namespace hocc::sim;

namespace {

enum class Body { kOff, kArms, kCarry, kCarryWalkOnly };

void run_frames(benchmark::State& state, const char* config, Body body = Body::kOff) {
  DataConfig cfg = DataConfig::load(hocc::test::source_dir() + "/configs/data/" + config);
  cfg.ego_body.enabled = body != Body::kOff;
  cfg.ego_body.carry_box = body == Body::kCarry || body == Body::kCarryWalkOnly;
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);                                 // the walk (and traffic) of the carrying config
  if (body == Body::kCarryWalkOnly) cfg.ego_body.enabled = false;  // ... rendered without the body
  const Rig rig = scaled_rig(Rig::load(cfg.rig_path), cfg.image_scale);
  FrameSimulator sim(clip, rig, cfg);
  SimStats st;
  double encode_s = 0;
  size_t bytes = 0;
  int f = 0;
  for (auto _ : state) {
    auto o = sim.frame(f, &st);
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::vector<uint8_t>> bufs(o.images.size() + o.self_masks.size());
    parallel_for(o.images.size(), 0, 1, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        std::vector<int> params = cfg.image_format == "jpg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 92}
                                                            : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 3};
        cv::imencode("." + cfg.image_format, o.images[i], bufs[i], params);
        if (!o.self_masks.empty())
          cv::imencode(".png", o.self_masks[i], bufs[o.images.size() + i], self_mask_png_params());
      }
    });
    encode_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& b : bufs) bytes += b.size();
    benchmark::DoNotOptimize(o.sweep.xyz_m.data());
    f = (f + 1) % clip.num_frames();
  }
  const double n = double(st.frames);
  state.counters["cam_cast_s"] = st.camera_cast_s / n;
  state.counters["cam_shade_s"] = st.camera_shade_s / n;
  state.counters["lidar_cast_s"] = st.lidar_cast_s / n;
  state.counters["lidar_post_s"] = st.lidar_post_s / n;
  state.counters["dynamic_s"] = st.dynamic_s / n;
  state.counters["encode_s"] = encode_s / n;
  state.counters["image_kB"] = double(bytes) / n / 1024;
  state.counters["static_tris"] = double(clip.scene().static_mesh.num_triangles());
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_FramePaper960x768(benchmark::State& s) { run_frames(s, "home_paper.yaml"); }
void BM_FrameQuick240x192(benchmark::State& s) { run_frames(s, "home_quick.yaml"); }
void BM_FramePaper960x768Body(benchmark::State& s) { run_frames(s, "home_paper.yaml", Body::kCarry); }
void BM_FramePaper960x768CarryWalk(benchmark::State& s) { run_frames(s, "home_paper.yaml", Body::kCarryWalkOnly); }
void BM_FramePaper960x768BodyNoBox(benchmark::State& s) { run_frames(s, "home_paper.yaml", Body::kArms); }
void BM_FrameQuick240x192Body(benchmark::State& s) { run_frames(s, "home_quick.yaml", Body::kCarry); }
void BM_FrameQuick240x192CarryWalk(benchmark::State& s) { run_frames(s, "home_quick.yaml", Body::kCarryWalkOnly); }
void BM_FrameQuick240x192BodyNoBox(benchmark::State& s) { run_frames(s, "home_quick.yaml", Body::kArms); }

void BM_SceneAndWalkHome(benchmark::State& state) {
  const DataConfig cfg = DataConfig::load(hocc::test::source_dir() + "/configs/data/home_quick.yaml");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  int i = 0;
  for (auto _ : state) {
    const SimClip clip(cfg, cls, i++ % cfg.num_clips());
    benchmark::DoNotOptimize(clip.frames().data());
  }
}

}  // namespace

BENCHMARK(BM_FramePaper960x768)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(5.0);
BENCHMARK(BM_FrameQuick240x192)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(3.0);
// The body variants, each beside the baseline on its own walk (see the top).
#define HOCC_FRAME_BENCHMARK(fn, seconds) \
  BENCHMARK(fn)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(seconds)
HOCC_FRAME_BENCHMARK(BM_FramePaper960x768Body, 5.0);
HOCC_FRAME_BENCHMARK(BM_FramePaper960x768CarryWalk, 5.0);
HOCC_FRAME_BENCHMARK(BM_FramePaper960x768BodyNoBox, 5.0);
HOCC_FRAME_BENCHMARK(BM_FrameQuick240x192Body, 3.0);
HOCC_FRAME_BENCHMARK(BM_FrameQuick240x192CarryWalk, 3.0);
HOCC_FRAME_BENCHMARK(BM_FrameQuick240x192BodyNoBox, 3.0);
BENCHMARK(BM_SceneAndWalkHome)->Unit(benchmark::kMillisecond)->UseRealTime();
