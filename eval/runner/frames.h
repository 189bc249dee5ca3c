// Dataset frames -> network inputs (models::FrameBatch) and training targets.
//
// Per frame: the rig's raw images (BGR -> RGB, resized to the model's input, ImageNet-normalised
// by models::image_to_tensor); the LiDAR sweep in the frame's ego frame
// (T_ego_from_rig * T_ego_from_lidar, optionally de-skewed point by point with the capture time
// and odometry / head-tilt poses interpolated between frames); T_ego_from_cam including the
// frame's head tilt; the odometry pose T_world_from_ego_odom (what a robot has) for temporal
// warping; labels masked by the label mask and downsampled to the model's output stride.
// Decoded frames are cached in memory when the whole set fits in `cache_max_mb`.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "data/dataset.h"
#include "models/model.h"
#include "models/undistort.h"

namespace hocc::runner {

struct LoaderOptions {
  std::pair<int64_t, int64_t> image_size{0, 0};  ///< (W, H); (0, 0): the model takes no images
  /// Remap every raw image to its pinhole camera (models::ImageUndistorter) before the resize:
  /// the model's `image_input: undistorted` (OccupancyModel::undistorted_input()).
  bool undistort_images = false;
  int64_t output_stride = 1;
  bool motion_compensation = true;
  std::string label_mask = "camera";  ///< camera | lidar | camera_and_lidar | none
  bool need_labels = true;
  int64_t cache_max_mb = 3072;
};

/// One decoded frame.
struct FrameSample {
  torch::Tensor images;            ///< [N, 3, H, W] float, or undefined (no images)
  torch::Tensor points;            ///< [P, 4] float: x, y, z (ego frame of the frame), intensity
  torch::Tensor point_labels;      ///< [P] uint8 point annotation aligned with points, or undefined
  torch::Tensor T_ego_from_cam;    ///< [N, 4, 4] float64, with the frame's head tilt
  torch::Tensor T_world_from_ego;  ///< [4, 4] float64, odometry
  torch::Tensor target;            ///< [X', Y', Z'] uint8 (output grid), or undefined
  size_t bytes() const;
};

class FrameLoader {
 public:
  /// `clips`: the clip names the loader serves (indices of get() refer to this list).
  FrameLoader(const Dataset& dataset, std::vector<std::string> clips, LoaderOptions opt);
  const std::vector<std::string>& clips() const { return clips_; }
  const ClipInfo& clip_info(int clip) const { return dataset_.clip(clips_[size_t(clip)]); }
  std::vector<int> frames_per_clip() const;
  bool caching() const { return cache_enabled_; }

  /// Decodes (or returns the cached) frame.
  FrameSample get(int clip, int frame);
  FrameSample load(int clip, int frame) const;

  /// Stacks samples into a batch; `sequence_start[b]` per sample.
  models::FrameBatch collate(const std::vector<FrameSample>& samples, const std::vector<bool>& sequence_start) const;
  /// [B, X', Y', Z'] int64 targets of the samples.
  static torch::Tensor targets(const std::vector<FrameSample>& samples);

  /// The LiDAR sweep of a frame as [P, 4] (x, y, z in the frame's ego frame, intensity);
  /// `labels`, when given, receives the point labels [P] uint8 (255 where the sweep has none).
  torch::Tensor lidar_points(int clip, int frame, torch::Tensor* labels = nullptr) const;

 private:
  const Dataset& dataset_;
  std::vector<std::string> clips_;
  LoaderOptions opt_;
  std::vector<CameraModel> cameras_;
  std::vector<models::ImageUndistorter> undistorters_;  ///< per camera, when undistort_images
  bool cache_enabled_ = false;
  std::map<std::pair<int, int>, FrameSample> cache_;
};

/// Logits [B, K, X', Y', Z'] -> labels [B, X' s, Y' s, Z' s] uint8: argmax on the output grid,
/// then nearest repetition. Identical to argmax(models::upsample_logits(logits, s)) (the repeated
/// logits are equal, ties included) and s^3 times cheaper.
torch::Tensor labels_from_logits(const torch::Tensor& logits, int64_t s);

/// The odometry pose and head tilt of a clip at time `t_s` (seconds from the clip start),
/// interpolated between the frames around it (clamped to the first / last frame).
std::pair<Transform, Transform> odometry_at(const ClipInfo& clip, double t_s);

}  // namespace hocc::runner
