// Where walkers may go and how the humanoid walks: a 2D free-space map of the static scene, a
// grid planner, the ego walk (speed / turn-rate limited path following, head bob and sway) and
// the odometry estimate with drift.
//
// Frames: all positions are in the scene frame (data/sim/scene.h: z up, floor at z = 0, metres).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <random>
#include <vector>

#include "core/transform.h"
#include "data/sim/scene.h"

namespace hocc {
class ConfigNode;
}

namespace hocc::sim {

/// Occupancy of the scene's floor plan: a cell is blocked when static geometry lies between
/// z_lo and z_hi above it (conservatively, by the xy bounding box of each such triangle) or when it
/// lies in one of Scene::no_walk.
class FreeMap {
 public:
  static FreeMap build(const Scene& scene, double cell_m = 0.1, double z_lo_m = 0.05, double z_hi_m = 1.9);
  /// Same map with blocked cells grown by `radius_m` (clearance of a walker of that radius).
  FreeMap inflated(double radius_m) const;
  bool free(const Eigen::Vector2d& xy_m) const;
  /// True if every cell along the segment is free (sampled at a quarter cell).
  bool segment_free(const Eigen::Vector2d& a_m, const Eigen::Vector2d& b_m) const;
  /// Shortest 8-connected path between free points, shortcut by line of sight; nullopt if none.
  std::optional<std::vector<Eigen::Vector2d>> plan(const Eigen::Vector2d& from_m, const Eigen::Vector2d& to_m) const;
  /// Nearest free cell centre within `radius_m` of xy (xy itself when free); nullopt if none.
  std::optional<Eigen::Vector2d> nearest_free(const Eigen::Vector2d& xy_m, double radius_m) const;
  /// Cells reachable from `xy_m` (flat mask), empty when xy is blocked.
  std::vector<uint8_t> reachable(const Eigen::Vector2d& xy_m) const;
  /// A uniformly drawn free cell centre (of `mask` when given); nullopt when there is none.
  std::optional<Eigen::Vector2d> random_free(std::mt19937_64& rng, const std::vector<uint8_t>* mask = nullptr) const;
  /// Free-cell count and the largest free connected region's cell (for a start point).
  std::optional<Eigen::Vector2d> largest_region_point() const;

  int nx = 0, ny = 0;
  double cell_m = 0.1;
  Eigen::Vector2d origin_m{0, 0};  ///< lower corner of cell (0, 0)
  std::vector<uint8_t> blocked;    ///< nx * ny, index = iy * nx + ix

 private:
  bool cell_free(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < nx && iy < ny && !blocked[size_t(iy) * nx + ix];
  }
  Eigen::Vector2i cell_of(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d centre(int ix, int iy) const;
};

/// How the humanoid walks (the `walk:` map of a data config).
struct WalkParams {
  double max_speed_mps = 1.2;
  double max_turn_rate_radps = 0.4;
  double head_height_m = 1.45;  ///< ego origin above the floor at the top of the bob: with
                                ///< the bob the floor stays inside the grid's lowest layer
  double bob_m = 0.025;         ///< vertical gait bob amplitude at full speed
  double pitch_sway_deg = 1.5;  ///< head pitch sway amplitude (the neck stabiliser's residual)
  double roll_sway_deg = 1.0;
  double clearance_m = 0.3;  ///< distance kept to static geometry
  double step_hz = 1.8;      ///< steps per second at full speed
  double pause_prob = 0.15;  ///< chance of pausing (looking around) at a goal
  static WalkParams from_config(const ConfigNode& node);
};

/// Odometry error model (the `odometry:` map): errors grow with distance walked and turned.
struct OdometryParams {
  double scale_sigma = 0.01;                ///< 1-sigma scale error of travelled distance (per clip)
  double yaw_bias_sigma_radpm = 0.003;      ///< 1-sigma yaw drift per metre (per clip constant)
  double trans_noise_m_per_sqrt_m = 0.01;   ///< random-walk translation noise
  double yaw_noise_rad_per_sqrt_m = 0.002;  ///< random-walk yaw noise
  double z_noise_m_per_sqrt_m = 0.003;      ///< random-walk height noise
  double tilt_noise_rad = 0.002;            ///< white roll / pitch error of the gravity estimate
  /// Reads the keys above and `noise_scale` (default 1, in [0, 10]), a factor applied to all of
  /// them: 0 gives exact odometry, and the draws are the same for every factor.
  static OdometryParams from_config(const ConfigNode& node);
};

/// The ego walk of one clip, sampled at 100 Hz from t = -warmup to the end; poses interpolate.
class Walk {
 public:
  /// Plans and simulates the walk on `free_map` (FreeMap::build of the scene, not inflated: paths
  /// keep params.clearance_m, the motion itself at least clearance_m - 0.1) for `duration_s`
  /// seconds; deterministic in `seed`. Throws InputError when the scene has no free space.
  static Walk simulate(const FreeMap& free_map, const WalkParams& params, double duration_s, uint64_t seed);
  /// Ground-truth ego pose at time t (s from the clip start): gravity-aligned head frame.
  Transform T_scene_from_ego(double t) const;
  /// Head tilt (pitch, roll) at time t: the rotation T_ego_from_rig of FrameInfo.
  Transform T_ego_from_rig(double t) const;
  /// Walking speed (m/s) and yaw rate (rad/s) at t, from the samples.
  double speed(double t) const;
  double yaw_rate(double t) const;
  double duration_s() const { return duration_; }

  /// Arm swing of the gait at t (data/sim/ego_body.h): sin(pi * step phase) scaled by the speed
  /// ratio v / max_speed (0 standing, +-1 at full speed); +1 = left arm fully forward.
  double arm_swing(double t) const;

  struct Sample {
    double x, y, yaw, z, pitch, roll, v, w;
    double step_phase = 0;   ///< steps taken since the warm-up start (one stride = 2 steps)
    double speed_ratio = 0;  ///< min(1, v / max_speed_mps), what scales bob and sway
  };
  const std::vector<Sample>& samples() const { return samples_; }

 private:
  static constexpr double kDt = 0.01;
  static constexpr double kWarmup = 2.0;
  std::vector<Sample> samples_;
  double duration_ = 0;
  Sample at(double t) const;
};

/// Odometry poses at the given times: the ground-truth motion between consecutive times
/// integrated with the error model, starting at T_world_from_scene * T_scene_from_ego(times[0]).
std::vector<Transform> odometry(const Walk& walk, const std::vector<double>& times_s,
                                const Transform& T_world_from_scene, const OdometryParams& params, uint64_t seed);

}  // namespace hocc::sim
