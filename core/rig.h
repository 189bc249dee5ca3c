// The sensor rig: cameras and a LiDAR, each with intrinsics and its extrinsic T_ego_from_sensor.
//
// Extrinsics are in the ego frame of a level head (see transform.h). Loaded from YAML
// (configs/rig/humanoid_head.yaml):
//   name: humanoid_head
//   cameras:
//     - name: front
//       model: kannala_brandt | rational | pinhole
//       width: 960
//       height: 768
//       fov_deg: [118, 92]          # or fx, fy
//       cx: 479.5                   # optional, default image centre
//       cy: 383.5
//       distortion: [k1, k2, k3, k4]
//       T_ego_from_cam: {translation_m: [x, y, z], rpy_deg: [roll, pitch, yaw]}  # of the camera body
//                                                  # (x forward); the optical frame is derived
//   lidar:
//     name: lidar
//     beams_deg: {min: -52, max: 7, count: 40}   # or elevations_deg: [...]
//     azimuth_step_deg: 0.2
//     min_range_m: 0.1
//     max_range_m: 40
//     rate_hz: 10
//     range_noise_m: 0.02
//     T_ego_from_lidar: {translation_m: [...], rpy_deg: [...]}
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/transform.h"

namespace hocc {

class ConfigNode;

struct CameraSensor {
  std::string name;
  CameraModel model;
  Transform T_ego_from_cam = Transform::Identity();  ///< OpenCV optical frame -> ego
};

struct LidarSensor {
  std::string name = "lidar";
  std::vector<double> elevations_deg;  ///< one per beam (ring r = index), ascending
  double azimuth_step_deg = 0.2;
  double min_range_m = 0.1;  ///< blind zone
  double max_range_m = 40.0;
  double rate_hz = 10.0;        ///< sweeps per second
  double range_noise_m = 0.02;  ///< 1-sigma range noise
  Transform T_ego_from_lidar = Transform::Identity();
  int num_azimuths() const;
};

struct Rig {
  std::string name;
  std::vector<CameraSensor> cameras;
  LidarSensor lidar;

  const CameraSensor& camera(const std::string& name) const;
  /// Reads and validates a rig (every camera's calibration over its image; LiDAR values in range).
  static Rig from_config(const ConfigNode& node);
  static Rig load(const std::filesystem::path& yaml_path);
  /// Writes the rig as YAML with explicit intrinsics (fx, fy, cx, cy) and rotations as quaternions.
  std::string to_yaml() const;
};

/// Rotation from a camera body frame (x forward, y left, z up) to the OpenCV optical frame.
Transform body_from_optical();

}  // namespace hocc
