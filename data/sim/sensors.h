// Sensor simulation: camera images through the rig's distortion model and LiDAR sweeps with
// per-point time, noise, dropouts and glass transmission. Geometry comes from a RayCaster
// whose static and dynamic meshes are in the scene frame (data/sim/scene.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rig.h"
#include "data/dataset.h"
#include "data/sim/raycaster.h"
#include "data/sim/scene.h"

namespace hocc {
class ConfigNode;
}

namespace hocc::sim {

/// Camera options (the `camera:` map of a data config).
struct CameraSimParams {
  double noise_sigma = 2.0;  ///< 1-sigma per-channel sensor noise, 8-bit levels
  bool shadows = true;       ///< hard shadows of the key light (one shadow ray per pixel)
  double exposure = 1.0;     ///< gain on the linear radiance
  double vignetting = 0.25;  ///< brightness loss at the image corner (cos^4-like falloff)
  static CameraSimParams from_config(const ConfigNode& node);
};

/// LiDAR options (the `lidar:` map); range noise, blind zone and max range come from the rig.
struct LidarSimParams {
  double dropout_prob = 0.01;       ///< random loss of a return
  double glass_return_prob = 0.12;  ///< chance that glass returns a point (else the ray passes)
  double intensity_noise = 0.03;    ///< 1-sigma additive intensity noise
  double dark_dropout = 0.25;       ///< extra loss for very dark surfaces (reflectivity < 0.1) at max range
  static LidarSimParams from_config(const ConfigNode& node);
};

/// Time spent in a render, seconds (summed over calls).
struct RenderStats {
  double cast_s = 0, shade_s = 0;
  size_t rays = 0;
};

/// Per-pixel result of a render, for tests and inspection.
struct PixelHit {
  float t = -1;  ///< primary-ray distance, metres (< 0: nothing hit)
  uint8_t class_id = 0;
  int32_t object = -1;
};

/// Albedo (linear RGB 0..1) of a surface point: material pattern at scene position `p` with
/// normal `n`, varied per object instance by `appearance_seed`.
Eigen::Vector3f albedo(Material m, uint32_t appearance_seed, const Eigen::Vector3f& p, const Eigen::Vector3f& n);

/// Renders a raw (distorted) BGR 8-bit image of `cam` at pose T_scene_from_cam (OpenCV camera
/// frame, see core/camera.h) using its ray table; the caster must hold the scene's geometry at the
/// image's capture time (the body, if any, at ray time 0). Noise is a function of (noise_seed,
/// pixel) only. `hits` (optional) receives the primary hit of every pixel (row-major);
/// `self_mask` (optional) a CV_8UC1 image, 1 where the primary ray hits the robot's own body.
cv::Mat render_camera(const RayCaster& caster, const Scene& scene, const CameraModel& cam, const RayTable& rays,
                      const Transform& T_scene_from_cam, const CameraSimParams& params, uint64_t noise_seed,
                      RenderStats* stats = nullptr, std::vector<PixelHit>* hits = nullptr,
                      cv::Mat* self_mask = nullptr);

/// The geometry stage of a sweep (simulate_lidar): every emitted beam, column-major (beam i is
/// column i / rings, ring i % rings), and the surface that returns it after glass transmission;
/// no range noise, no dropout. Each beam meets the caster's body (if any) at its column's time.
struct LidarBeams {
  int rings = 0;
  std::vector<double> column_time_s;       ///< capture time of each column relative to the frame
  std::vector<Eigen::Vector3f> origin;     ///< scene frame, metres, the sensor at its column's time
  std::vector<Eigen::Vector3f> dir;        ///< unit, scene frame
  std::vector<Eigen::Vector3f> dir_lidar;  ///< unit, LiDAR frame
  std::vector<Hit> hit;                    ///< t < 0: nothing within max_range + 1 m
};
LidarBeams cast_lidar_beams(const RayCaster& caster, const LidarSensor& lidar,
                            const std::function<Transform(double time_s)>& T_scene_from_lidar_at,
                            const LidarSimParams& params, uint64_t noise_seed, RenderStats* stats = nullptr);

/// Simulates one sweep of `lidar` centred on the frame time: column j of the num_azimuths()
/// columns (azimuth -180 deg + j * step, counter-clockwise) is captured at time
/// time_s = (j + 0.5) / num_azimuths / rate_hz - 0.5 / rate_hz relative to the frame, from the
/// pose T_scene_from_lidar_at(time_s) (the ego moves during the sweep); each point is stored in the
/// LiDAR frame of its own capture time. The caster holds dynamic objects at the frame time.
/// Returns with range in [min_range, max_range] only; noise depends on (noise_seed, ray) only.
/// Returns from the robot's own body keep its label kEgoBodyLabel and instance 0.
LidarSweep simulate_lidar(const RayCaster& caster, const Scene& scene, const LidarSensor& lidar,
                          const std::function<Transform(double time_s)>& T_scene_from_lidar_at,
                          const LidarSimParams& params, uint64_t noise_seed, RenderStats* stats = nullptr);

/// Deterministic hash of (seed, index) to a uniform value in [0, 1).
double hash_uniform(uint64_t seed, uint64_t index);

}  // namespace hocc::sim
