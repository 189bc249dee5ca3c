// Dynamic objects that keep clear of the ego humanoid and of each other. The scene generator gives
// pedestrians, robots and carts paths that avoid static geometry only; the ego walk is planned
// after it. Without this step a pedestrian can walk through the robot's head (the ground truth
// then has a person inside the ego, and the cameras see nothing but the inside of a head).
//
// Frames: scene frame (data/sim/scene.h), metres; times are seconds from the clip's start.
#pragma once

#include <vector>

#include "data/sim/scene.h"
#include "data/sim/walk.h"

namespace hocc::sim {

/// How close dynamic objects may come (the `traffic:` map of a data config).
struct TrafficParams {
  double ego_clearance_m = 0.35;  ///< radius of the cylinder around the ego (vertical through the
                                  ///< head) that no dynamic object's box may enter
  double object_gap_m = 0.05;     ///< gap kept between any two dynamic objects' footprints
  /// A box the ego carries (ego_body.carry_box): a disc at carried_centre_m (ego frame xy, metres)
  /// of radius carried_radius_m that no dynamic object's footprint may enter either; radius 0 =
  /// none. Set by the simulator from the ego body, not a config key.
  Eigen::Vector2d carried_centre_m{0, 0};
  double carried_radius_m = 0;
  static TrafficParams from_config(const ConfigNode& node);
};

/// A dynamic object's footprint: a circle that holds its box at every pose (scene xy).
struct FootprintCircle {
  Eigen::Vector2d centre_m{0, 0};
  double radius_m = 0;
};

/// The circle that holds object `index`'s box at time t (local mesh bounds over a gait cycle and
/// what it supports, grown by 0.05 m; position and heading from its path).
FootprintCircle object_footprint(const Scene& scene, int index, double t);

/// True if the object's motion is stationary (one point, or no speed).
bool is_stationary(const SceneObject& o);

/// Blocks the floor cells under every stationary dynamic object on `map`, grown by `grow_m`, so
/// that the ego walk, which keeps clearance only to blocked cells, walks around them.
void block_stationary_objects(const Scene& scene, double grow_m, FreeMap* map);

/// What keep_clear changed.
struct TrafficReport {
  int rephased = 0;  ///< moving objects started at another point of their path
  int parked = 0;    ///< moving objects for which no phase worked: made stationary out of the way
  int removed = 0;   ///< objects that still conflicted: moved outside the scene (never seen)
};

/// Re-times the moving dynamic objects so that over [0, duration_s] (checked every 0.05 s) none
/// comes within p.ego_clearance_m of the walk's ego xy, none enters the carried box's disc, and no
/// two come within p.object_gap_m of
/// each other. Objects are taken in order; each keeps its phase when that is clear, else the first
/// clear one of 32 phases along its back-and-forth path, else it parks at the clear point of its
/// path farthest from the walk, else it is moved outside the scene. Stationary objects are left
/// as they are (block_stationary_objects keeps the walk off them). Deterministic.
TrafficReport keep_clear(Scene* scene, const Walk& walk, double duration_s, const TrafficParams& p);

}  // namespace hocc::sim
