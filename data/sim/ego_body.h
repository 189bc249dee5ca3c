// The humanoid's own body below the head rig: torso, shoulder yoke, neck and upper arms that swing
// with the gait, optionally a box carried in front with both hands. It is what the head sensors
// see of the robot itself (self-occlusion), never part of the scene's ground truth: its triangles
// carry class id kEgoBodyLabel (core/classset.h), so LiDAR returns from it are labelled 254 and
// camera pixels that see it go into the frame's self-mask (docs/FORMAT.md).
//
// Frame: the ego frame (data/sim/walk.h: the gravity-aligned head frame, x forward, y left, z up,
// origin at the head), metres. The body hangs from the ego, so it bobs and turns with it but does
// not follow the head's pitch / roll sway (that is the neck's residual, T_ego_from_rig).
//
// The `ego_body:` map of a data config (docs/SIMULATOR.md), all optional, off by default:
//   ego_body: {enabled: true, carry_box: true, arm_swing_deg: 20, ...}
// Arm poses: swinging with the gait (default), carrying a box (carry_box) or reaching forward over
// a table (reach); the last two exclude each other.
#pragma once

#include <Eigen/Core>

#include "data/sim/scene.h"

namespace hocc {
class ConfigNode;
}

namespace hocc::sim {

struct EgoBodyParams {
  bool enabled = false;
  double shoulder_width_m = 0.50;  ///< outer edge to outer edge of the shoulder yoke (y)
  double shoulder_drop_m = 0.17;   ///< top of the shoulders below the ego origin
  double torso_width_m = 0.30;     ///< y
  double torso_depth_m = 0.22;     ///< x
  double torso_height_m = 0.60;    ///< from the shoulder top down
  double arm_length_m = 0.30;      ///< upper arm, shoulder joint to elbow
  double arm_radius_m = 0.05;
  double arm_swing_deg = 20;  ///< fore / aft amplitude at full walking speed
  bool carry_box = false;     ///< a box held in front with both hands (arms then do not swing)
  bool reach = false;  ///< arms held forward at table height, hands 0.5 m ahead (tabletop work; no swing, no box)
  Eigen::Vector3d box_size_m{0.30, 0.40, 0.25};  ///< depth (x), width (y), height (z)
  double box_forward_m = 0.42;                   ///< box centre ahead of the ego origin (x)
  double box_drop_m = 0.55;                      ///< box centre below the ego origin
  static EgoBodyParams from_config(const ConfigNode& node);
};

/// The body's mesh in the ego frame for an arm swing in [-1, 1] (Walk::arm_swing: +1 = left arm
/// fully forward, the right one back). Every triangle has class kEgoBodyLabel, object -1 (no
/// scene object) and casts shadows; the same topology for every swing (motion key frames).
Mesh ego_body_mesh(const EgoBodyParams& params, double arm_swing);

/// In the reach pose, how far ahead of the ego origin (x, metres) the forearms end.
double reach_hands_forward_m(const EgoBodyParams& params);

}  // namespace hocc::sim
