// The robot's own body: a few boxes and cylinders, posed by the arm swing.
#include "data/sim/ego_body.h"

#include <cmath>

#include "core/classset.h"
#include "core/config.h"

namespace hocc::sim {

namespace {
constexpr double kYokeHeight = 0.12, kYokeDepth = 0.16;  // shoulder yoke, metres
constexpr double kCarryArmDeg = 40;                      // upper arms forward while carrying
constexpr double kReachArmDeg = 60;                      // upper arms forward over a table
constexpr double kReachForearm = 0.30;                   // elbow to the hand's end, level
constexpr double kNeckRadius = 0.05, kNeckTop = 0.10;    // neck from the shoulders to 10 cm below the head
constexpr int kSegments = 10;

/// Rotation about y taking +z to (sin a, 0, -cos a): a limb hanging down, swung forward by a.
Transform hang(double a_rad) { return Transform(Eigen::AngleAxisd(kPi - a_rad, Eigen::Vector3d::UnitY())); }
}  // namespace

EgoBodyParams EgoBodyParams::from_config(const ConfigNode& n) {
  EgoBodyParams p;
  p.enabled = n.get<bool>("enabled", p.enabled);
  auto len = [&](const char* k, double& v, double lo, double hi) {
    v = n.get<double>(k, v);
    if (!(v >= lo && v <= hi))
      n.fail_key(k, "expected a length in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] m");
  };
  len("shoulder_width_m", p.shoulder_width_m, 0.1, 1.2);
  len("shoulder_drop_m", p.shoulder_drop_m, 0.1, 1.0);  // below the sensors (LiDAR 12 cm above the head)
  len("torso_width_m", p.torso_width_m, 0.05, 1.2);
  len("torso_depth_m", p.torso_depth_m, 0.05, 1.0);
  len("torso_height_m", p.torso_height_m, 0.05, 1.5);
  len("arm_length_m", p.arm_length_m, 0.05, 1.0);
  len("arm_radius_m", p.arm_radius_m, 0.01, 0.2);
  p.arm_swing_deg = n.get<double>("arm_swing_deg", p.arm_swing_deg);
  if (!(p.arm_swing_deg >= 0 && p.arm_swing_deg <= 60))
    n.fail_key("arm_swing_deg", "expected an amplitude in [0, 60] degrees");
  p.carry_box = n.get<bool>("carry_box", p.carry_box);
  p.reach = n.get<bool>("reach", p.reach);
  if (n.has("box_size_m")) {
    const auto v = n.get<std::vector<double>>("box_size_m");
    if (v.size() != 3 || !(v[0] > 0.02 && v[1] > 0.02 && v[2] > 0.02 && v[0] <= 1.5 && v[1] <= 1.5 && v[2] <= 1.5))
      n.fail_key("box_size_m", "expected [depth, width, height] in (0.02, 1.5] m");
    p.box_size_m = {v[0], v[1], v[2]};
  }
  len("box_forward_m", p.box_forward_m, 0.0, 1.5);
  len("box_drop_m", p.box_drop_m, 0.1, 1.5);
  n.finish();
  if (p.carry_box && p.reach) n.fail_key("reach", "the arms cannot reach forward while they carry the box");
  if (2 * p.arm_radius_m >= p.shoulder_width_m) n.fail_key("arm_radius_m", "the arms do not fit the shoulder width");
  if (p.carry_box && p.box_drop_m - 0.5 * p.box_size_m.z() < 0.1)
    n.fail_key("box_drop_m", "the box's top must stay 0.1 m below the head (its sensors)");
  return p;
}

double reach_hands_forward_m(const EgoBodyParams& P) {
  return P.arm_length_m * std::sin(kReachArmDeg * kPi / 180) + kReachForearm;
}

Mesh ego_body_mesh(const EgoBodyParams& P, double swing) {
  Mesh m;
  Attr shell;
  shell.class_id = kEgoBodyLabel;
  shell.material = Material::kPlastic;
  shell.object = -1;
  const double top = -P.shoulder_drop_m;
  add_box(m, {kYokeDepth, P.shoulder_width_m, kYokeHeight}, translation({0, 0, top - 0.5 * kYokeHeight}), shell);
  add_box(m, {P.torso_depth_m, P.torso_width_m, P.torso_height_m}, translation({0, 0, top - 0.5 * P.torso_height_m}),
          shell);
  if (P.shoulder_drop_m > kNeckTop)
    add_cylinder(m, kNeckRadius, P.shoulder_drop_m - kNeckTop, translation({0, 0, top}), shell, kSegments);
  // Upper arms from the shoulder joints (inside the yoke's outer ends), opposite swings.
  const double amp = P.arm_swing_deg * kPi / 180;
  const double y = 0.5 * P.shoulder_width_m - P.arm_radius_m, z = top - 0.5 * kYokeHeight;
  for (int side : {+1, -1}) {
    const double a = P.carry_box ? kCarryArmDeg * kPi / 180 : P.reach ? kReachArmDeg * kPi / 180 : side * amp * swing;
    const Eigen::Vector3d joint(0, side * y, z);
    add_cylinder(m, P.arm_radius_m, P.arm_length_m, translation(joint) * hang(a), shell, kSegments);
    if (!P.carry_box && !P.reach) continue;
    // Forearms level from the elbows: to the box's centre line along its sides, or forward.
    const Eigen::Vector3d elbow = joint + P.arm_length_m * Eigen::Vector3d(std::sin(a), 0, -std::cos(a));
    const double reach = P.reach ? kReachForearm : P.box_forward_m - elbow.x();
    if (reach > 0.01)
      add_cylinder(m, 0.8 * P.arm_radius_m, reach, translation(elbow) * hang(0.5 * kPi), shell, kSegments);
  }
  if (P.carry_box) {
    Attr box = shell;
    box.material = Material::kCardboard;
    add_box(m, P.box_size_m, translation({P.box_forward_m, 0, -P.box_drop_m}), box);
  }
  return m;
}

}  // namespace hocc::sim
