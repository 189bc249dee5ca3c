#include "data/sim/traffic.h"

#include <cmath>
#include <limits>

#include "core/config.h"

namespace hocc::sim {

namespace {

constexpr double kDt = 0.05;          // s between checked instants (a walker moves <= 6 cm)
constexpr double kLimbMargin = 0.05;  // m: the boxes' own 2 cm margin and what 16 instants miss

struct LocalBounds {
  Eigen::Vector2d centre{0, 0};  // in the object's local frame
  double radius = 0;
};

LocalBounds local_bounds(const Scene& scene, int index) {
  // The local mesh over a whole gait cycle (legs and arms swing, a stride is ~0.7 s): the union
  // of its bounds at 16 instants 0.1 s apart.
  Eigen::AlignedBox2d bb;
  for (int k = 0; k < 16; ++k) {
    Transform T;
    const Mesh m = scene.object_local_mesh(index, 0.1 * k, &T);
    for (const auto& v : m.vertices) bb.extend(v.head<2>().cast<double>());
    if (k == 0) {
      const Transform T_local_from_scene = T.inverse();
      for (const auto& p : scene.objects[size_t(index)].support_points_scene)
        bb.extend((T_local_from_scene * p).head<2>());
    }
  }
  if (bb.isEmpty()) return {};
  return {bb.center(), 0.5 * bb.sizes().norm() + kLimbMargin};
}

FootprintCircle at(const SceneObject& o, const LocalBounds& lb, double t) {
  Eigen::Vector2d xy;
  double yaw;
  o.motion.pose_at(t, &xy, &yaw);
  const Eigen::Vector2d off(std::cos(yaw) * lb.centre.x() - std::sin(yaw) * lb.centre.y(),
                            std::sin(yaw) * lb.centre.x() + std::cos(yaw) * lb.centre.y());
  return {xy + off, lb.radius};
}

}  // namespace

TrafficParams TrafficParams::from_config(const ConfigNode& n) {
  TrafficParams p;
  p.ego_clearance_m = n.get<double>("ego_clearance_m", p.ego_clearance_m);
  p.object_gap_m = n.get<double>("object_gap_m", p.object_gap_m);
  n.finish();
  if (!(p.ego_clearance_m >= 0 && p.ego_clearance_m < 3)) n.fail_key("ego_clearance_m", "expected [0, 3) m");
  if (!(p.object_gap_m >= 0 && p.object_gap_m < 3)) n.fail_key("object_gap_m", "expected [0, 3) m");
  return p;
}

bool is_stationary(const SceneObject& o) { return o.motion.points.size() < 2 || !(o.motion.speed_mps > 0); }

FootprintCircle object_footprint(const Scene& scene, int index, double t) {
  return at(scene.objects.at(size_t(index)), local_bounds(scene, index), t);
}

void block_stationary_objects(const Scene& scene, double grow_m, FreeMap* map) {
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    if (!o.dynamic || !is_stationary(o)) continue;
    const FootprintCircle c = object_footprint(scene, int(i), 0.0);
    const double r = c.radius_m + grow_m;
    for (int iy = 0; iy < map->ny; ++iy)
      for (int ix = 0; ix < map->nx; ++ix) {
        const Eigen::Vector2d p = map->origin_m + Eigen::Vector2d(ix + 0.5, iy + 0.5) * map->cell_m;
        // A cell is blocked when any part of it is within r (half a cell diagonal of slack).
        if ((p - c.centre_m).norm() <= r + 0.7072 * map->cell_m) map->blocked[size_t(iy) * map->nx + ix] = 1;
      }
  }
}

TrafficReport keep_clear(Scene* scene, const Walk& walk, double duration_s, const TrafficParams& p) {
  TrafficReport rep;
  const int steps = int(std::ceil(duration_s / kDt)) + 1;
  std::vector<Eigen::Vector2d> ego(static_cast<size_t>(steps)), carried(static_cast<size_t>(steps));
  for (int s = 0; s < steps; ++s) {
    const Transform T = walk.T_scene_from_ego(std::min(duration_s, s * kDt));
    ego[size_t(s)] = T.translation().head<2>();
    carried[size_t(s)] = (T * Eigen::Vector3d(p.carried_centre_m.x(), p.carried_centre_m.y(), 0)).head<2>();
  }
  // Footprints of the objects accepted so far, per instant.
  std::vector<std::vector<FootprintCircle>> placed;
  auto track = [&](const SceneObject& o, const LocalBounds& lb) {
    std::vector<FootprintCircle> v(static_cast<size_t>(steps));
    for (int s = 0; s < steps; ++s) v[size_t(s)] = at(o, lb, std::min(duration_s, s * kDt));
    return v;
  };
  auto clear = [&](const std::vector<FootprintCircle>& v) {
    for (int s = 0; s < steps; ++s) {
      const FootprintCircle& c = v[size_t(s)];
      if ((c.centre_m - ego[size_t(s)]).norm() < c.radius_m + p.ego_clearance_m) return false;
      if (p.carried_radius_m > 0 && (c.centre_m - carried[size_t(s)]).norm() < c.radius_m + p.carried_radius_m)
        return false;
      for (const auto& q : placed)
        if ((c.centre_m - q[size_t(s)].centre_m).norm() < c.radius_m + q[size_t(s)].radius_m + p.object_gap_m)
          return false;
    }
    return true;
  };
  for (size_t i = 0; i < scene->objects.size(); ++i) {
    SceneObject& o = scene->objects[i];
    if (!o.dynamic) continue;
    const LocalBounds lb = local_bounds(*scene, int(i));
    std::vector<FootprintCircle> v = track(o, lb);
    if (!is_stationary(o) && !clear(v)) {
      const PathMotion orig = o.motion;
      const double period = 2 * orig.length();
      bool ok = false;
      for (int k = 1; k < 32 && !ok; ++k) {
        o.motion.start_s = std::fmod(orig.start_s + period * k / 32.0, period);
        v = track(o, lb);
        ok = clear(v);
      }
      if (ok) {
        ++rep.rephased;
      } else {
        // Park: the clear point of the path farthest from the walk.
        double best = -1;
        PathMotion park = orig;
        for (int k = 0; k < 64; ++k) {
          PathMotion m = orig;
          m.start_s = orig.length() * k / 63.0;
          Eigen::Vector2d xy;
          double yaw;
          m.pose_at(0.0, &xy, &yaw);
          o.motion = PathMotion{{xy}, 0.0, 0.0, yaw};
          v = track(o, lb);
          if (!clear(v)) continue;
          double d = std::numeric_limits<double>::infinity();
          for (const auto& e : ego) d = std::min(d, (e - xy).norm());
          if (d > best) {
            best = d;
            park = o.motion;
          }
        }
        if (best >= 0) {
          o.motion = park;
          ++rep.parked;
        } else {
          // Far outside the scene: never within any sensor's range, never in the grid.
          o.motion = PathMotion{{scene->bounds_hi + Eigen::Vector2d(1000.0 + 10.0 * double(i), 1000.0)}, 0.0, 0.0, 0.0};
          ++rep.removed;
        }
        v = track(o, lb);
      }
    }
    placed.push_back(std::move(v));
  }
  return rep;
}

}  // namespace hocc::sim
