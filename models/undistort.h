// The "undistorted input" ablation: raw distorted images remapped with OpenCV (cv::remap) to a
// pinhole camera with the same fx, fy, cx, cy and size; the network then projects with the plain
// pinhole model. The map is built once per camera through hocc::CameraModel::project (the one
// camera model, so rational and Kannala-Brandt are handled alike).
#pragma once

#include <opencv2/core.hpp>

#include "core/camera.h"

namespace hocc::models {

/// Pinhole camera with the same intrinsics and size as `cam`, distortion removed.
CameraModel undistorted_camera(const CameraModel& cam);

class ImageUndistorter {
 public:
  explicit ImageUndistorter(const CameraModel& cam);
  /// Pinhole output camera (undistorted_camera(cam)).
  const CameraModel& pinhole() const { return pinhole_; }
  /// Remaps a raw image of the camera's size (bilinear; pixels whose ray the distorted camera
  /// does not image, or images outside its frame, become black). Size mismatch -> InputError.
  cv::Mat apply(const cv::Mat& raw) const;

 private:
  CameraModel cam_, pinhole_;
  cv::Mat map_x_, map_y_;  ///< CV_32F, output pixel -> raw pixel
};

}  // namespace hocc::models
