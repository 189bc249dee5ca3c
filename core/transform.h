// Frames and rigid transforms: one convention for all of hocc.
//
// Frames (all right-handed, metres):
//   world  - fixed frame of a clip (z up, gravity-aligned; origin where the clip starts).
//   ego    - the robot's egocentric frame at the head: x forward, y left, z up, gravity-aligned
//            (head pitch and roll removed; yaw follows the walking direction). The occupancy grid
//            (grid.h) lives in this frame.
//   head   - the rig as mounted on the head: like ego but with the head's pitch and roll
//            (T_ego_from_head is a pure rotation). Sensor extrinsics are given in the ego frame of
//            a level head; hocc folds the head sway into the per-frame poses, see data/.
//   cam    - OpenCV camera frame: x right, y down, z forward (optical axis).
//   lidar  - the LiDAR's own frame: x forward, y left, z up at the sensor.
//   box    - a dynamic object's frame: origin at the box centre, x along its heading, z up.
// A transform is named T_<to>_from_<from>: p_to = T_to_from_from * p_from. So
// T_world_from_ego maps ego-frame points into the world (it is the ego pose), and
// T_ego_from_cam is a camera's extrinsic calibration. Compose right to left:
// T_world_from_cam = T_world_from_ego * T_ego_from_cam.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace hocc {

using Transform = Eigen::Isometry3d;

inline constexpr double kPi = 3.14159265358979323846;

/// Elementary transforms: a translation (metres) and rotations about the parent's x, y and z axes
/// (radians, right-handed).
inline Transform translation(double x_m, double y_m, double z_m) {
  return Transform(Eigen::Translation3d(x_m, y_m, z_m));
}
inline Transform translation(const Eigen::Vector3d& t_m) { return Transform(Eigen::Translation3d(t_m)); }
inline Transform rot_x(double rad) { return Transform(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX())); }
inline Transform rot_y(double rad) { return Transform(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY())); }
inline Transform rot_z(double rad) { return Transform(Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ())); }

/// From a translation (metres) and a unit quaternion given as [w, x, y, z] (normalised here).
Transform make_transform(const Eigen::Vector3d& t_m, const Eigen::Vector4d& q_wxyz);
/// From a translation and roll, pitch, yaw in radians (R = Rz(yaw) * Ry(pitch) * Rx(roll)).
Transform make_transform_rpy(const Eigen::Vector3d& t_m, double roll_rad, double pitch_rad, double yaw_rad);
/// Quaternion [w, x, y, z] of a transform's rotation (w >= 0).
Eigen::Vector4d quaternion_wxyz(const Transform& T);
/// Row-major 4x4 as 16 numbers (for JSON), and back (checks the last row and orthonormality;
/// throws InputError naming `where`). NaN or Inf anywhere is an error.
std::array<double, 16> to_row_major(const Transform& T);
Transform from_row_major(const std::vector<double>& m, const std::string& where);
/// True if every entry is finite.
bool is_finite(const Transform& T);
/// Interpolates between two poses: linear in translation, slerp in rotation; s in [0, 1].
Transform interpolate(const Transform& a, const Transform& b, double s);
/// Yaw (rad) of a transform's x axis in its parent frame's xy plane.
double yaw_of(const Transform& T);

}  // namespace hocc
