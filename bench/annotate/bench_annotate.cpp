// Speed of the annotation pipeline on a generated 200-frame clip at 0.1 m (the budget:
// at most 2 minutes on 2 cores, end to end including masks and writing labels.npz).
//
// The clip: a 16 x 12 m room (floor, four walls, 24 pieces of furniture as boxes) with three
// pedestrians walking straight lines back and forth; the ego walks a rounded loop at 1 m/s while
// turning; the report's head rig (configs/rig/humanoid_head.yaml: 6 cameras 960 x 768, a 40-beam
// LiDAR at 0.2 deg, ~70k returns per sweep with per-point times over 0.1 s); the humanoid grid
// 200 x 200 x 24. Generated once into $TMP/hocc_bench_annotate_<frames> (not timed; reused).
//
// Environment: HOCC_BENCH_FRAMES (default 200); HOCC_FIDELITY_* (BM_SimulatedDatasetFidelity, below).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <sys/resource.h>
#include <unistd.h>

#include "core/grid.h"
#include "core/rig.h"
#include "data/annotate/annotate.h"
#include "data/annotate/fidelity.h"
#include "data/annotate/visibility.h"
#include "data/annotate/voxelize.h"
#include "data/dataset.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

struct Obj {
  Eigen::Vector3d c0, v, size;  // world; moving objects bounce between c0 and c0 + v * period
  int cls, inst;
  double period = 0;
  Eigen::Vector3d center(double t) const {
    if (period <= 0) return c0;
    const double ph = std::fmod(t, 2 * period);
    return c0 + v * (ph < period ? ph : 2 * period - ph);
  }
};

Transform ego_pose(double t) {
  // A loop of radius 3 m around the room centre, 1 m/s, yaw along the path.
  const double w = 1.0 / 3.0, a = w * t;
  return make_transform_rpy({3 * std::sin(a), 3 * (1 - std::cos(a)) - 1.5, 1.5}, 0, 0, a);
}

int frames_wanted() {
  const char* e = std::getenv("HOCC_BENCH_FRAMES");
  return e ? std::max(2, std::atoi(e)) : 200;
}

fs::path generate(int frames) {
  // Reused by later runs: clip.json is written last, so its presence means the clip is complete.
  const fs::path root = fs::temp_directory_path() / ("hocc_bench_annotate_v2_" + std::to_string(frames));
  if (fs::exists(root / "c0" / "clip.json")) return root;
  fs::remove_all(root);
  const Rig rig = Rig::load(fs::path(hocc::test::source_dir()) / "configs/rig/humanoid_head.yaml");
  const GridSpec grid = GridSpec::humanoid();
  std::vector<Obj> objs;
  // Floor z = 0, walls of the 16 x 12 m room centred on (0, 0).
  objs.push_back({{0, 0, -0.05}, {0, 0, 0}, {16, 12, 0.1}, 5, 0});
  objs.push_back({{8.05, 0, 1.4}, {0, 0, 0}, {0.1, 12, 2.8}, 6, 0});
  objs.push_back({{-8.05, 0, 1.4}, {0, 0, 0}, {0.1, 12, 2.8}, 6, 0});
  objs.push_back({{0, 6.05, 1.4}, {0, 0, 0}, {16, 0.1, 2.8}, 6, 0});
  objs.push_back({{0, -6.05, 1.4}, {0, 0, 0}, {16, 0.1, 2.8}, 6, 0});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-7.3, 7.3), uy(-5.3, 5.3), us(0.4, 1.2), uh(0.4, 1.8);
  const int furniture[] = {3, 4, 9, 10, 11, 12};
  for (int i = 0; i < 24; ++i) {
    const double h = uh(rng);
    objs.push_back({{ux(rng), uy(rng), h / 2}, {0, 0, 0}, {us(rng), us(rng), h}, furniture[i % 6], 0});
  }
  for (int p = 0; p < 3; ++p)
    objs.push_back({{-5.0 + 3 * p, -4.0 + p, 0.85}, {0.4 + 0.3 * p, 1.0, 0}, {0.5, 0.5, 1.7}, 1, 10 + p, 6.0});

  DatasetMeta meta;
  meta.name = "bench_annotate";
  meta.scene_type = "home";
  meta.clips = {"c0"};
  meta.splits["all"] = {"c0"};
  DatasetWriter w(root, meta, fs::path(hocc::test::source_dir()) / "configs/classes/home.yaml", grid, rig);
  ClipInfo clip;
  clip.name = "c0";
  const int naz = rig.lidar.num_azimuths();
  std::normal_distribution<double> noise(0, rig.lidar.range_noise_m), unit(0, 1);
  Transform odom = ego_pose(0);
  for (int f = 0; f < frames; ++f) {
    FrameInfo fi;
    char id[16];
    std::snprintf(id, sizeof id, "%06d", f);
    fi.id = id;
    fi.timestamp_s = 0.1 * f;
    fi.T_world_from_ego = ego_pose(fi.timestamp_s);
    // Odometry: the true increment with a bias and noise (~1.5 cm and 0.3 deg per frame: drift).
    if (f > 0)
      odom = odom * (ego_pose(0.1 * (f - 1)).inverse() * fi.T_world_from_ego) *
             make_transform_rpy({0.01 + 0.003 * unit(rng), 0.008 + 0.003 * unit(rng), 0.001}, 0, 0,
                                0.005 + 0.001 * unit(rng));
    fi.T_world_from_ego_odom = odom;
    clip.frames.push_back(fi);
    LidarSweep sw;
    sw.reserve(size_t(naz) * rig.lidar.elevations_deg.size());
    for (int a = 0; a < naz; ++a) {
      const double t = -0.05 + 0.1 * a / naz;
      const double tau = std::clamp(fi.timestamp_s + t, 0.0, 0.1 * (frames - 1));
      const Transform wl = ego_pose(tau) * rig.lidar.T_ego_from_lidar;
      const double az = a * rig.lidar.azimuth_step_deg * M_PI / 180;
      for (size_t r = 0; r < rig.lidar.elevations_deg.size(); ++r) {
        const double el = rig.lidar.elevations_deg[r] * M_PI / 180;
        const Eigen::Vector3d dl(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const Eigen::Vector3d o = wl.translation(), d = wl.linear() * dl;
        double best = rig.lidar.max_range_m;
        int hit = -1;
        for (size_t k = 0; k < objs.size(); ++k) {
          const Eigen::Vector3d c = objs[k].center(tau), lo = c - 0.5 * objs[k].size, hi = c + 0.5 * objs[k].size;
          double t0 = 0, t1 = best;
          bool ok = true;
          for (int ax = 0; ax < 3 && ok; ++ax) {
            if (std::abs(d[ax]) < 1e-12) {
              ok = o[ax] >= lo[ax] && o[ax] <= hi[ax];
              continue;
            }
            double ta = (lo[ax] - o[ax]) / d[ax], tb = (hi[ax] - o[ax]) / d[ax];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
            ok = t0 <= t1;
          }
          if (ok && t0 > 1e-6 && t0 < best) {
            best = t0;
            hit = int(k);
          }
        }
        if (hit < 0) continue;
        const double range = best + noise(rng);
        sw.push_back((dl * range).cast<float>(), 0.5f, uint16_t(r), float(t), uint8_t(objs[hit].cls), objs[hit].inst);
      }
    }
    w.write_lidar("c0", fi.id, sw);
    std::vector<Box> boxes;
    const Transform ew = fi.T_world_from_ego.inverse();
    for (const auto& ob : objs) {
      if (ob.inst <= 0) continue;
      Box b;
      b.id = ob.inst;
      b.class_id = ob.cls;
      b.center_m = ew * ob.center(fi.timestamp_s);
      b.size_m = ob.size;
      b.yaw_rad = -yaw_of(fi.T_world_from_ego);
      boxes.push_back(b);
    }
    w.write_boxes("c0", fi.id, boxes);
  }
  w.write_clip(clip);
  return root;
}

// Process CPU time (all threads, user + system), seconds: on a shared, loaded machine wall time
// says little; CPU time / 2 is the wall time on 2 idle cores for perfectly parallel work.
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const fs::path& dataset() {
  static const fs::path root = generate(frames_wanted());
  return root;
}

// annotate_clip of the bench clip timed by `state`, with its process CPU and pass times as counters.
annotate::ClipReport timed_annotate(benchmark::State& state, const Dataset& ds, const annotate::AnnotateOptions& opt) {
  annotate::ClipReport rep;
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    rep = annotate::annotate_clip(ds, "c0", opt);
    cpu += process_cpu_s() - c0;
  }
  state.counters["process_cpu_s"] = cpu / double(state.iterations());
  state.counters["pass1_s"] = rep.seconds_pass1;
  state.counters["pass2_s"] = rep.seconds_pass2;
  return rep;
}

// End to end: read, compensate, accumulate, voxelize, both masks, write every labels.npz.
void BM_AnnotateClip(benchmark::State& state) {
  const Dataset ds = Dataset::open(dataset());
  annotate::AnnotateOptions opt;
  opt.threads = 2;
  opt.camera_stride = int(state.range(0));
  const annotate::ClipReport rep = timed_annotate(state, ds, opt);
  state.counters["frames"] = double(rep.frames);
  state.counters["points_per_frame"] = double(rep.points) / rep.frames;
  state.counters["static_cells"] = double(rep.static_cells);
  state.counters["occupied_per_frame"] = double(rep.occupied_voxels) / rep.frames;
}
BENCHMARK(BM_AnnotateClip)->Arg(2)->Arg(4)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// --poses odometry --align icp end to end (camera stride 4: the alignment is what is measured),
// with the pose error of the drifting odometry and of the aligned poses.
void BM_AnnotateClipAligned(benchmark::State& state) {
  const Dataset ds = Dataset::open(dataset());
  annotate::AnnotateOptions opt;
  opt.threads = 2;
  opt.camera_stride = 4;
  opt.poses = annotate::PoseSource::kOdometry;
  opt.align = annotate::Alignment::kIcp;
  const annotate::ClipReport rep = timed_annotate(state, ds, opt);
  state.counters["align_s"] = rep.alignment.seconds;
  state.counters["align_failed"] = double(rep.alignment.failed.size());
  if (rep.odometry_error && rep.aligned_error) {
    state.counters["odom_trans_p95_m"] = rep.odometry_error->trans_p95_m;
    state.counters["odom_yaw_p95_deg"] = rep.odometry_error->yaw_p95_deg;
    state.counters["aligned_trans_p95_m"] = rep.aligned_error->trans_p95_m;
    state.counters["aligned_yaw_p95_deg"] = rep.aligned_error->yaw_p95_deg;
    state.counters["aligned_trans_max_m"] = rep.aligned_error->trans_max_m;
  }
}
BENCHMARK(BM_AnnotateClipAligned)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// One camera's mask_camera on a frame-like occupancy (the inner loop of pass 2).
void BM_CameraMask(benchmark::State& state) {
  const Rig rig = Rig::load(fs::path(hocc::test::source_dir()) / "configs/rig/humanoid_head.yaml");
  const GridSpec g = GridSpec::humanoid();
  std::vector<uint8_t> sem(g.num_voxels(), 0);
  for (int i = 0; i < g.dims.x(); ++i)  // floor and a ring of walls 5 m away
    for (int j = 0; j < g.dims.y(); ++j) {
      sem[g.flat(i, j, 0)] = 5;
      const Eigen::Vector3d c = g.center(i, j, 0);
      if (std::abs(c.head<2>().norm() - 5.0) < 0.07)
        for (int k = 0; k < g.dims.z(); ++k) sem[g.flat(i, j, k)] = 6;
    }
  const RayTable rays = annotate::reduced_ray_table(rig.cameras[0].model, int(state.range(0)));
  std::vector<uint8_t> mask(g.num_voxels(), 0);
  for (auto _ : state) {
    std::fill(mask.begin(), mask.end(), 0);
    benchmark::DoNotOptimize(annotate::mark_camera_visible(g, sem, 0, rig.cameras[0].T_ego_from_cam, rays, &mask));
  }
}
BENCHMARK(BM_CameraMask)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// A simulated dataset end to end (annotate every clip, then fidelity against the true surfaces),
// the figures of results/annotate/fidelity_*.{json,md}. Runs only when HOCC_FIDELITY_DATASET names
// a dataset made by `hocc simulate` (its labels.npz are (re)written) and HOCC_FIDELITY_OUT the
// JSON to write; HOCC_FIDELITY_POSES = gt (default) | odometry; HOCC_FIDELITY_STRIDE = every n-th
// frame for the comparison (default 1).
void BM_SimulatedDatasetFidelity(benchmark::State& state) {
  const char* data = std::getenv("HOCC_FIDELITY_DATASET");
  const char* out = std::getenv("HOCC_FIDELITY_OUT");
  if (!data || !out) {
    state.SkipWithError("set HOCC_FIDELITY_DATASET and HOCC_FIDELITY_OUT");
    for (auto _ : state) {}
    return;
  }
  const char* poses_env = std::getenv("HOCC_FIDELITY_POSES");
  const std::string poses = poses_env ? poses_env : "gt";
  const Dataset ds = Dataset::open(data);
  annotate::AnnotateOptions opt;
  opt.threads = 2;
  opt.poses = annotate::parse_pose_source(poses);
  annotate::FidelityOptions fo;
  fo.threads = 2;
  if (const char* st = std::getenv("HOCC_FIDELITY_STRIDE")) fo.frame_stride = std::max(1, std::atoi(st));
  double cpu = 0, annotate_s = 0;
  uint64_t frames = 0;
  annotate::FidelityStats all;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& c : ds.meta().clips) frames += annotate::annotate_clip(ds, c, opt).frames_written;
    annotate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu += process_cpu_s() - c0;
    all = annotate::write_fidelity_report(ds, ds.meta().clips, fo, poses, opt.camera_stride, out);
  }
  state.counters["frames"] = double(frames);
  state.counters["annotate_wall_s"] = annotate_s;
  state.counters["annotate_process_cpu_s"] = cpu;
  state.counters["miou"] = all.miou(false);
  state.counters["geometric_iou"] = all.geometric_iou(false);
  state.counters["never_observed"] = all.true_occupied ? double(all.never_observed) / all.true_occupied : 0;
}
BENCHMARK(BM_SimulatedDatasetFidelity)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
