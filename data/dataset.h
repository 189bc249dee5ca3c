// The hocc dataset on disk (docs/FORMAT.md): reading, writing and validation.
//
//   DATASET/
//     dataset.yaml              format, name, scene type, class set, grid, splits, clips
//     classes.yaml              the class set (core/classset.h schema)
//     rig.yaml                  the calibration (core/rig.h schema)
//     <clip>/clip.json          frames: id, timestamp, ground-truth and odometry ego poses, head tilt
//     <clip>/<frame>/<camera>.png|jpg   raw distorted images, one per rig camera (name = camera name)
//     <clip>/<frame>/lidar.pcd  the sweep in the LiDAR frame at each point's capture time:
//                               x y z (m) intensity (0..1) ring time (s from the frame timestamp)
//                               label (class id) instance (0 = none)
//                               (label 254 = kEgoBodyLabel: a return from the robot's own body)
//     <clip>/<frame>/self_mask/<camera>.png  only with the simulator's ego_body on: 8-bit, 1 where
//                               the pixel sees the robot's own body, 0 elsewhere
//     <clip>/<frame>/boxes.json dynamic objects at the frame timestamp, ego frame
//     <clip>/<frame>/labels.npz occupancy ground truth (core/occupancy.h), after `hocc annotate`
//
// So DATASET/<clip>/<frame>/labels.npz is Occ3D's layout and a dataset is a valid GT root.
// Every read validates what it reads; an error names clip, frame, file and field.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/classset.h"
#include "core/error.h"
#include "core/grid.h"
#include "core/occupancy.h"
#include "core/rig.h"
#include "core/transform.h"

namespace hocc {

/// A dynamic object's 3D box at one frame, in that frame's ego frame.
struct Box {
  int id = 0;                         ///< instance id, stable over the clip (> 0)
  int class_id = 0;                   ///< class of the class set
  Eigen::Vector3d center_m{0, 0, 0};  ///< box centre, ego frame
  Eigen::Vector3d size_m{1, 1, 1};    ///< length (along heading), width, height
  double yaw_rad = 0;                 ///< heading about ego z
  /// Special posture (sitting, bending, carrying): the box also holds other objects, so points
  /// inside belong to the object only where their point label says so.
  bool special_posture = false;

  Transform T_ego_from_box() const;
  /// True if an ego-frame point lies inside the box grown by `margin_m` on every side.
  bool contains(const Eigen::Vector3d& p_ego_m, double margin_m = 0.0) const;
};

/// One LiDAR sweep, structure of arrays; points in the LiDAR frame at their capture time.
struct LidarSweep {
  std::vector<Eigen::Vector3f> xyz_m;
  std::vector<float> intensity;   ///< 0..1
  std::vector<uint16_t> ring;     ///< beam index (0 = lowest elevation)
  std::vector<float> time_s;      ///< capture time relative to the frame timestamp
  std::vector<uint8_t> label;     ///< class id (point-wise annotation)
  std::vector<int32_t> instance;  ///< object id (Box::id), 0 for static points
  size_t size() const { return xyz_m.size(); }
  void reserve(size_t n);
  void push_back(const Eigen::Vector3f& p, float inten, uint16_t r, float t, uint8_t l, int32_t inst);
};

struct FrameInfo {
  std::string id;                                           ///< folder name, e.g. "000012"
  double timestamp_s = 0;                                   ///< seconds from the start of the clip
  Transform T_world_from_ego = Transform::Identity();       ///< ground-truth pose
  Transform T_world_from_ego_odom = Transform::Identity();  ///< the robot's own estimate
  /// Head tilt at this frame (pitch, roll: pure rotation): sensor poses in the ego frame are
  /// T_ego_from_rig * T_ego_from_sensor of the rig (calibrated with a level head).
  Transform T_ego_from_rig = Transform::Identity();
};

struct ClipInfo {
  std::string name;
  std::string scene;  ///< free text, e.g. "home/apartment"
  std::vector<FrameInfo> frames;
};

struct DatasetMeta {
  std::string name;
  std::string scene_type;  ///< home | industrial | outdoor | recorded ...
  double frame_rate_hz = 10;
  std::string image_format = "png";                        ///< png | jpg
  std::map<std::string, std::vector<std::string>> splits;  ///< split name -> clip names
  std::vector<std::string> clips;                          ///< all clips, in order
  /// Free-form record of how the data was made (config, seed, tool versions), as YAML text of a
  /// map; empty when absent. Read back verbatim and written again by DatasetWriter::write_meta.
  std::string provenance_yaml;
};

class Dataset {
 public:
  /// Opens and validates the metadata (dataset.yaml, classes.yaml, rig.yaml, every clip.json).
  static Dataset open(const std::filesystem::path& root);
  /// True if `root` looks like a hocc dataset (has dataset.yaml).
  static bool is_dataset(const std::filesystem::path& root);
  /// Reads and validates one clip's clip.json (frame ids, increasing timestamps in s, poses in the
  /// world frame); `name` is the clip's folder name. open() reads every clip with it.
  static ClipInfo read_clip(const std::filesystem::path& clip_json, const std::string& name);

  const std::filesystem::path& root() const { return root_; }
  const DatasetMeta& meta() const { return meta_; }
  const ClassSet& classes() const { return classes_; }
  const GridSpec& grid() const { return grid_; }
  const Rig& rig() const { return rig_; }
  const std::vector<ClipInfo>& clips() const { return clips_; }
  const ClipInfo& clip(const std::string& name) const;
  /// Clip names of a split ("train", "val", or "all").
  std::vector<std::string> split(const std::string& name) const;

  std::filesystem::path frame_dir(const std::string& clip, const std::string& frame) const;
  std::filesystem::path labels_path(const std::string& clip, const std::string& frame) const;
  LidarSweep read_lidar(const std::string& clip, const std::string& frame) const;
  std::vector<Box> read_boxes(const std::string& clip, const std::string& frame) const;
  /// BGR 8-bit image of a rig camera; size checked against the rig.
  cv::Mat read_image(const std::string& clip, const std::string& frame, const std::string& camera) const;
  /// Self-mask of a rig camera (CV_8UC1, 1 = the robot's own body, size checked against the rig),
  /// or an empty Mat when the frame has none (datasets simulated without ego_body).
  cv::Mat read_self_mask(const std::string& clip, const std::string& frame, const std::string& camera) const;
  /// Throws InputError naming the marker when the labels are incomplete (see kAnnotatingMarker).
  OccupancyFrame read_labels(const std::string& clip, const std::string& frame) const;
  bool has_labels(const std::string& clip, const std::string& frame) const;

  /// DATASET/.annotating exists while `hocc annotate` rewrites the labels and is removed when all
  /// are written: a dataset that has it (an annotate run was killed) mixes old and new labels, and
  /// reading its labels is an error until annotate runs again.
  static constexpr const char* kAnnotatingMarker = ".annotating";

  /// Reads every file of every frame and checks it; throws on the first problem.
  /// `check_labels`: also require labels.npz for every frame.
  void validate_all(bool check_labels) const;

 private:
  std::filesystem::path root_;
  DatasetMeta meta_;
  ClassSet classes_;
  GridSpec grid_;
  Rig rig_;
  std::vector<ClipInfo> clips_;
  bool labels_incomplete_ = false;  ///< kAnnotatingMarker was there when the dataset was opened
};

/// cv::imencode parameters of self-masks: a 1-bit PNG (a mask of 0 / 1 packs to one bit a pixel,
/// ~9x faster to encode than 8 bits at 960 x 768), run-length zlib.
std::vector<int> self_mask_png_params();

/// Writes a dataset; files are written atomically and clips can be written in any order.
class DatasetWriter {
 public:
  /// Creates root (must be empty or absent) with dataset.yaml, classes.yaml, rig.yaml.
  /// `classes_yaml_path` is copied verbatim so that the class set keeps its comments.
  DatasetWriter(std::filesystem::path root, DatasetMeta meta, const std::filesystem::path& classes_yaml_path,
                const GridSpec& grid, const Rig& rig);
  void write_clip(const ClipInfo& clip) const;  ///< <clip>/clip.json
  void write_lidar(const std::string& clip, const std::string& frame, const LidarSweep& sweep) const;
  void write_boxes(const std::string& clip, const std::string& frame, const std::vector<Box>& boxes) const;
  void write_image(const std::string& clip, const std::string& frame, const std::string& camera,
                   const cv::Mat& bgr) const;
  /// <clip>/<frame>/self_mask/<camera>.png from a CV_8UC1 mask of 0 / 1.
  void write_self_mask(const std::string& clip, const std::string& frame, const std::string& camera,
                       const cv::Mat& mask) const;
  /// Rewrites dataset.yaml (after the clip list or splits change).
  void write_meta(const DatasetMeta& meta) const;
  /// Rewrites dataset.yaml of an existing dataset (keeps every other file), e.g. to change splits.
  static void rewrite_meta(const std::filesystem::path& root, const DatasetMeta& meta, const GridSpec& grid);
  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;
  GridSpec grid_;
  std::string image_ext_;
};

/// PCD (binary) with fields x y z intensity ring time label instance; reading also accepts ASCII
/// PCD and files without label / instance / ring / time (they default to 0).
LidarSweep read_pcd(const std::filesystem::path& path);
void write_pcd(const std::filesystem::path& path, const LidarSweep& sweep);

}  // namespace hocc
