// The dataset simulator: a data config (configs/data/*.yaml) -> clips of a humanoid walking
// through procedural scenes, with the head rig's images, LiDAR sweeps, boxes and poses, written
// in the hocc dataset format (data/dataset.h). Also rebuilds a clip's scene from a dataset's
// recorded provenance, so that the true surfaces of any frame can be sampled from the meshes.
//
// Data config (all keys in docs/SIMULATOR.md):
//   name: home_quick
//   scene_type: home | industrial | outdoor
//   rig: rig/humanoid_head.yaml          # relative to the configs folder (hocc::config_dir())
//   classes: classes/home.yaml           # idem
//   grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}
//   images: {scale: 0.25, format: png}
//   seed: 1
//   clips: {train: 4, val: 2, frames: 32}
//   scene: {...}  walk: {...}  traffic: {...}  odometry: {...}  camera: {...}  lidar: {...}
//   ego_body: {...}                      # the robot's own body in the sensors' view (default off)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/rig.h"
#include "data/dataset.h"
#include "data/sim/ego_body.h"
#include "data/sim/raycaster.h"
#include "data/sim/scene.h"
#include "data/sim/sensors.h"
#include "data/sim/traffic.h"
#include "data/sim/walk.h"

namespace hocc::sim {

struct DataConfig {
  std::string name;
  std::string scene_type;
  std::string source;                  ///< file the config came from (for errors and provenance)
  std::string text;                    ///< the config's full text
  std::filesystem::path rig_path;      ///< resolved
  std::filesystem::path classes_path;  ///< resolved
  GridSpec grid;
  double image_scale = 1.0;  ///< applied to every rig camera (CameraModel::scaled)
  std::string image_format = "png";
  uint64_t seed = 1;
  int train_clips = 1, val_clips = 0, frames_per_clip = 20;
  SceneParams scene;
  WalkParams walk;
  TrafficParams traffic;
  OdometryParams odometry;
  CameraSimParams camera;
  LidarSimParams lidar;
  EgoBodyParams ego_body;

  int num_clips() const { return train_clips + val_clips; }
  /// Clip name of clip index i: train_0000.. then val_0000..
  std::string clip_name(int index) const;
  /// Loads and validates a data config; InputError names file and key path.
  static DataConfig load(const std::filesystem::path& path);
  /// Parses config text; `source` names it in errors. Paths resolve against hocc::config_dir().
  static DataConfig parse(const std::string& text, const std::string& source);
};

/// One clip's world: its scene, the walk and the frame poses. Deterministic in (config, index).
class SimClip {
 public:
  SimClip(const DataConfig& config, const ClassSet& classes, int clip_index);

  int index() const { return index_; }
  const Scene& scene() const { return scene_; }
  const Walk& walk() const { return walk_; }
  /// The clip's world frame: the scene frame moved so that frame 0's ego pose is the identity.
  const Transform& T_world_from_scene() const { return T_world_from_scene_; }
  int num_frames() const { return static_cast<int>(frames_.size()); }
  /// Seconds from the clip start of frame f (f / frame rate).
  double frame_time(int f) const { return frames_.at(f).timestamp_s; }
  /// Frames with ground-truth and odometry poses and head tilt (what clip.json records).
  const std::vector<FrameInfo>& frames() const { return frames_; }
  /// Ego pose at any time t (s) in the scene frame, and the head's rig pose T_scene_from_rig.
  Transform T_scene_from_ego(double t) const { return walk_.T_scene_from_ego(t); }
  Transform T_scene_from_rig(double t) const { return walk_.T_scene_from_ego(t) * walk_.T_ego_from_rig(t); }
  /// Boxes of the dynamic objects at frame f, ego frame of that frame.
  std::vector<Box> boxes(int f) const;

  enum class OutFrame { kWorld, kEgo };
  /// Points sampled on every surface (static and dynamic, objects posed at frame f's time) at
  /// `spacing_m` (see sample_surfaces), in the clip's world frame or the ego frame of frame f,
  /// optionally cropped to a box of that output frame (e.g. the occupancy grid's range).
  SurfaceSamples sample_frame(int f, double spacing_m, OutFrame out,
                              const std::optional<Eigen::AlignedBox3d>& crop = std::nullopt) const;
  uint64_t noise_seed() const { return noise_seed_; }

 private:
  int index_;
  Scene scene_;
  Walk walk_;
  Transform T_world_from_scene_ = Transform::Identity();
  std::vector<FrameInfo> frames_;
  uint64_t noise_seed_ = 0;
};

/// Data config recorded in a simulated dataset's dataset.yaml (provenance.config_text), and the
/// index of a clip in it; InputError when the dataset was not simulated by hocc.
DataConfig config_from_provenance(const std::filesystem::path& dataset_root);
int clip_index_from_provenance(const std::filesystem::path& dataset_root, const std::string& clip_name);
/// Throws InputError unless the dataset's provenance.simulator_version is this build's
/// (core/build_info.h), i.e. unless its scenes can be rebuilt exactly; `allow_mismatch` skips it.
void check_simulator_version(const std::filesystem::path& dataset_root, bool allow_mismatch);
/// Rebuilds the clip `clip_name` of a simulated dataset (scene meshes, object motion, walk).
SimClip rebuild_clip(const std::filesystem::path& dataset_root, const std::string& clip_name);

/// Timing of a simulation run, seconds summed over frames.
struct SimStats {
  size_t frames = 0;
  double scene_s = 0;  ///< scene generation, walk planning, BVH builds
  double camera_cast_s = 0, camera_shade_s = 0, lidar_cast_s = 0, lidar_post_s = 0;
  double dynamic_s = 0;       ///< per-frame dynamic meshes and their BVH
  double encode_write_s = 0;  ///< image encoding, PCD / JSON writing
  double total_s = 0;
};

/// Renders the sensors of one clip frame by frame (used by simulate_dataset and the benchmarks).
class FrameSimulator {
 public:
  /// `rig` with cameras already scaled to the output size.
  FrameSimulator(const SimClip& clip, const Rig& rig, const DataConfig& config);
  struct Output {
    std::vector<cv::Mat> images;      ///< one BGR image per rig camera, rig order
    std::vector<cv::Mat> self_masks;  ///< with ego_body on: per camera CV_8UC1, 1 = body pixel; else empty
    LidarSweep sweep;
    std::vector<Box> boxes;
  };
  /// Simulates frame f (sets the dynamic geometry to the frame time first).
  Output frame(int f, SimStats* stats = nullptr);

  /// Exact sensor rays of frame f in that frame's ego frame (metres), to check visibility masks
  /// against (annotate --fidelity): origin, unit direction and the distance to the first true
  /// surface (t < 0: none). Cameras: every valid pixel ray of every rig camera, at the frame time
  /// (the camera's first hit, glass included). LiDAR: every emitted beam from the sensor at its
  /// column's capture time to the surface that returns it (glass transmission drawn as in the
  /// recorded sweep; no range noise; beams whose return was dropped included). Rays that meet the
  /// robot's own body observe nothing of the scene and are left out.
  struct TrueRays {
    std::vector<Eigen::Vector3f> origin, dir;
    std::vector<float> t;
  };
  TrueRays true_camera_rays(int f);
  TrueRays true_lidar_rays(int f);

 private:
  void set_frame(int f);  ///< dynamic geometry and body at frame f's time (kept until another frame)
  /// Key frames of the body over frame f's LiDAR sweep (scene frame), see RayCaster::set_body.
  static constexpr int kBodyKeyframes = 5;
  uint64_t lidar_seed(int f) const { return clip_.noise_seed() ^ (uint64_t(f) << 20) ^ 0xABCDull; }
  int dynamic_frame_ = -1;
  const SimClip& clip_;
  const Rig& rig_;
  const DataConfig& config_;
  RayCaster caster_;
  std::vector<RayTable> tables_;
};

/// The rig of a config with every camera scaled by config.image_scale (and re-validated).
Rig scaled_rig(const Rig& rig, double scale);

/// Generates the whole dataset into `out` (staged: nothing is left behind on failure; `out`
/// must not exist or be empty). Reports progress on stderr.
SimStats simulate_dataset(const DataConfig& config, const std::filesystem::path& out);

}  // namespace hocc::sim
