// Hand-made scenes for the annotation tests: axis-aligned boxes (static or moving at constant
// velocity), an ego moving at constant velocity without rotation, and an exact LiDAR ray caster,
// written as a hocc dataset with DatasetWriter. Knowing every hit point in the world lets the
// tests compute the expected occupancy independently of the pipeline.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/test_util.h"
#include "core/grid.h"
#include "core/rig.h"
#include "data/dataset.h"
#include "common/paths.h"

namespace hocc::test {

namespace fs = std::filesystem;

inline fs::path home_classes() { return fs::path(hocc::test::source_dir()) / "configs/classes/home.yaml"; }

/// 8 x 8 x 2.4 m grid at 0.1 m around the ego.
inline GridSpec small_grid() { return GridSpec::from_range({-4, -4, -1.5}, {4, 4, 0.9}, 0.1, "test grid"); }

/// A rig with one forward pinhole camera (90 x 73.7 deg) and a LiDAR with 1-deg beams from -40 to
/// +10 deg every 0.5 deg of azimuth.
inline Rig test_rig() {
  Rig r;
  r.name = "test_rig";
  CameraSensor c;
  c.name = "front";
  c.model.type = CameraModel::Type::kPinhole;
  c.model.width = 64;
  c.model.height = 48;
  c.model.fx = c.model.fy = 32;
  c.model.cx = 31.5;
  c.model.cy = 23.5;
  c.model.validate("test camera");
  c.T_ego_from_cam = Transform(Eigen::Translation3d(0.05, 0, 0)) * body_from_optical();
  r.cameras.push_back(c);
  for (int e = -40; e <= 10; ++e) r.lidar.elevations_deg.push_back(e);
  r.lidar.azimuth_step_deg = 0.5;
  r.lidar.min_range_m = 0.1;
  r.lidar.max_range_m = 40;
  r.lidar.T_ego_from_lidar = Transform(Eigen::Translation3d(0, 0, 0.12));
  return r;
}

struct SimObject {
  Eigen::Vector3d center0;   ///< world, at tau = 0
  Eigen::Vector3d velocity;  ///< m/s, world
  Eigen::Vector3d size;
  int class_id = 0;
  int instance = 0;  ///< > 0: a dynamic object written to boxes.json
  bool special_posture = false;
  Eigen::Vector3d center(double tau) const { return center0 + velocity * tau; }
};

struct SimHit {
  Eigen::Vector3d p_world;
  int frame;
  int object;  ///< index into SimScene::objects
  double tau;  ///< capture time, s from the clip start
};

struct SimScene {
  std::vector<SimObject> objects;
  Eigen::Vector3d ego0{0, 0, 0}, ego_velocity{0, 0, 0};
  int frames = 10;
  double dt = 0.1;
  double sweep_s = 0.1;  ///< points spread over [-sweep/2, sweep/2) around the frame time
  /// Motion is clamped to the clip's time span (the pipeline holds poses beyond its ends).
  double clamp_tau(double tau) const { return std::clamp(tau, 0.0, dt * (frames - 1)); }
  Eigen::Vector3d ego(double tau) const { return ego0 + ego_velocity * clamp_tau(tau); }
  std::vector<SimHit> hits;  ///< filled by write()

  /// Writes the dataset (one clip "c0") and fills `hits`. `odom_offset` is applied to the odometry
  /// poses (world offset), `tweak` may edit each frame's sweep before it is written.
  void write(const fs::path& root, const Rig& rig, const GridSpec& grid,
             const Transform& odom_offset = Transform::Identity(),
             const std::function<void(int, LidarSweep&)>& tweak = {}) {
    DatasetMeta meta;
    meta.name = "test";
    meta.scene_type = "test";
    meta.clips = {"c0"};
    meta.splits["all"] = {"c0"};
    DatasetWriter w(root, meta, home_classes(), grid, rig);
    ClipInfo clip;
    clip.name = "c0";
    hits.clear();
    const Eigen::Vector3d lidar_t = rig.lidar.T_ego_from_lidar.translation();
    const int naz = int(std::lround(360.0 / rig.lidar.azimuth_step_deg));
    for (int f = 0; f < frames; ++f) {
      FrameInfo fi;
      char id[16];
      std::snprintf(id, sizeof id, "%06d", f);
      fi.id = id;
      fi.timestamp_s = f * dt;
      fi.T_world_from_ego = Transform(Eigen::Translation3d(ego(fi.timestamp_s)));
      fi.T_world_from_ego_odom = odom_offset * fi.T_world_from_ego;
      clip.frames.push_back(fi);
      LidarSweep sw;
      for (int a = 0; a < naz; ++a) {
        const double t = -0.5 * sweep_s + sweep_s * a / naz;
        const double tau = fi.timestamp_s + t;
        const Eigen::Vector3d o = ego(tau) + lidar_t;
        const double az = a * rig.lidar.azimuth_step_deg * M_PI / 180;
        for (size_t r = 0; r < rig.lidar.elevations_deg.size(); ++r) {
          const double el = rig.lidar.elevations_deg[r] * M_PI / 180;
          const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
          double best = rig.lidar.max_range_m;
          int hit = -1;
          for (size_t k = 0; k < objects.size(); ++k) {
            const Eigen::Vector3d c = objects[k].center(clamp_tau(tau));
            const Eigen::Vector3d lo = c - 0.5 * objects[k].size, hi = c + 0.5 * objects[k].size;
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
          const Eigen::Vector3d pw = o + best * d;
          hits.push_back({pw, f, hit, tau});
          sw.push_back((pw - o).cast<float>(), 0.5f, uint16_t(r), float(t), uint8_t(objects[hit].class_id),
                       objects[hit].instance);
        }
      }
      if (tweak) tweak(f, sw);
      w.write_lidar("c0", fi.id, sw);
      std::vector<Box> boxes;
      for (const auto& ob : objects) {
        if (ob.instance <= 0) continue;
        Box b;
        b.id = ob.instance;
        b.class_id = ob.class_id;
        b.center_m = ob.center(fi.timestamp_s) - ego(fi.timestamp_s);
        b.size_m = ob.size;
        b.special_posture = ob.special_posture;
        boxes.push_back(b);
      }
      w.write_boxes("c0", fi.id, boxes);
    }
    w.write_clip(clip);
  }
};

/// Flat indices of the voxels holding the hits of objects `objs` (all frames), seen from the ego
/// frame of frame f; a hit on a moving object moves with it (constant in its box frame).
inline std::set<size_t> expected_voxels(const SimScene& s, const GridSpec& g, const std::set<int>& objs, int f) {
  std::set<size_t> out;
  const double tf = f * s.dt;
  for (const auto& h : s.hits) {
    if (!objs.count(h.object)) continue;
    const SimObject& ob = s.objects[h.object];
    const Eigen::Vector3d p_box = h.p_world - ob.center(s.clamp_tau(h.tau));
    const Eigen::Vector3d p_ego = p_box + ob.center(tf) - s.ego(tf);
    auto v = g.voxel_of(p_ego);
    if (v) out.insert(g.flat(v->x(), v->y(), v->z()));
  }
  return out;
}

inline double iou(const std::set<size_t>& a, const std::set<size_t>& b) {
  size_t inter = 0;
  for (size_t x : a) inter += b.count(x);
  const size_t uni = a.size() + b.size() - inter;
  return uni == 0 ? 1.0 : double(inter) / double(uni);
}

inline std::set<size_t> voxels_with(const std::vector<uint8_t>& sem, uint8_t label) {
  std::set<size_t> out;
  for (size_t i = 0; i < sem.size(); ++i)
    if (sem[i] == label) out.insert(i);
  return out;
}

}  // namespace hocc::test
