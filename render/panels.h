// Image panels built on the voxel renderer and on camera images: ground truth | prediction | error,
// legends, the six-camera mosaic and panorama, LiDAR views and LiDAR points projected into images.
//
// Frames as everywhere in hocc (core/transform.h): grids and rendered points in the ego frame,
// sensor data in the sensor's frame, carried to ego by the rig extrinsics and the frame's head tilt
// (T_ego_from_rig). Images are OpenCV BGR 8-bit.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/atomic_file.h"
#include "core/classset.h"
#include "core/grid.h"
#include "core/rig.h"
#include "core/transform.h"
#include "render/voxel_renderer.h"

namespace hocc::render {

// write_png (core/atomic_file.h) writes the panels.

// ---- error view ----

/// Per-voxel outcome of a prediction against the ground truth.
enum class ErrorKind : uint8_t {
  kNone = 0,           ///< both free, GT ignored, or outside the mask: not drawn
  kTruePositive = 1,   ///< both occupied, same class
  kFalsePositive = 2,  ///< GT free, prediction occupied
  kFalseNegative = 3,  ///< GT occupied, prediction free
  kWrongClass = 4,     ///< both occupied, different classes
};
inline constexpr int kNumErrorKinds = 5;

struct ErrorCounts {
  std::array<size_t, kNumErrorKinds> count{};  ///< indexed by ErrorKind
};

/// Classifies every voxel (x-major arrays of grid.num_voxels()). A voxel counts as occupied when its
/// id is neither the free id nor the ignore id; a GT ignore voxel is kNone whatever is predicted,
/// a predicted ignore id counts as occupied by an unknown class. `mask` (optional, same size, 0/1,
/// e.g. mask_camera) restricts the comparison to voxels where it is 1.
std::vector<uint8_t> classify_errors(const std::vector<uint8_t>& gt, const std::vector<uint8_t>& pred,
                                     const ClassSet& classes, const std::vector<uint8_t>* mask = nullptr,
                                     ErrorCounts* counts = nullptr);
/// The voxels a sensor observed: 1 where either mask (optional, 0/1, `voxels` long, empty = absent)
/// is 1; empty when neither is given. Throws InputError for a mask of another size.
std::vector<uint8_t> observed_mask(size_t voxels, const std::vector<uint8_t>* mask_camera,
                                   const std::vector<uint8_t>* mask_lidar);
/// Palette of the error view: TP green, FP vermillion, FN blue, wrong class purple (colour-blind safe
/// Okabe-Ito hues), kNone not drawn.
VoxelPalette error_palette();
const char* error_kind_name(ErrorKind k);

// ---- panels with titles and legends ----

/// Adds a title bar above an image (text with cv::putText).
cv::Mat with_title(const cv::Mat& img, const std::string& title);
/// A legend strip `width` pixels wide: a swatch and a name per entry, wrapped over rows.
cv::Mat legend_strip(const std::vector<std::pair<Rgb, std::string>>& entries, int width);
/// Legend entries of the classes present in any of `label_arrays` (free and ignore left out).
std::vector<std::pair<Rgb, std::string>> class_legend(const ClassSet& classes,
                                                      const std::vector<const std::vector<uint8_t>*>& label_arrays);

struct ComparisonPanel {
  /// GT | prediction | error view; with masks, a 2 x 2 grid of GT | prediction above the error
  /// views over the observed voxels | inside the camera mask. Titled, with class and error legends
  /// (the counts of each error view in its own legend row).
  cv::Mat image;
  ErrorCounts counts;                    ///< the error view over the observed voxels (every voxel without masks)
  std::optional<ErrorCounts> in_camera;  ///< the error view inside the camera mask, when given
  size_t observed_voxels = 0;            ///< voxels in the LiDAR or the camera mask (0: no masks given)
  size_t camera_voxels = 0;              ///< voxels in the camera mask
  size_t grid_voxels = 0;
  /// The counts as a caption: both views, labelled, and a warning when the camera mask holds fewer
  /// than 10 voxels or 0.1 % of the grid (every camera ray stopped next to the sensors: the in-mask
  /// view and the metrics say little about the frame).
  std::string summary() const;
};
/// Renders GT, prediction and the error views through the same camera, each panel options.width x
/// options.height. The masks (optional, 0/1 per voxel, empty = absent): with either, the first
/// error view covers the voxels in their union (observed by a sensor), and with mask_camera a
/// second one covers the voxels inside it.
ComparisonPanel comparison_panel(Renderer& renderer, const GridSpec& grid, const ClassSet& classes,
                                 const std::vector<uint8_t>& gt, const std::vector<uint8_t>& pred,
                                 const ViewCamera& camera, const RenderOptions& options,
                                 const std::vector<uint8_t>* mask_camera = nullptr,
                                 const std::vector<uint8_t>* mask_lidar = nullptr);

// ---- camera images ----

/// The images in rig order as a grid of `columns` tiles, each scaled to `tile_width` pixels wide
/// (keeping its aspect) and labelled with its camera name. All images must be non-empty.
cv::Mat camera_mosaic(const std::vector<cv::Mat>& images, const std::vector<std::string>& names, int tile_width,
                      int columns = 3);
/// A panoramic strip: the images scaled to `height` pixels and placed left to right by the yaw of
/// their optical axis in the ego frame, from the robot's left-rear through the front to its
/// right-rear (yaw +180 deg .. -180 deg), labelled.
cv::Mat panorama_strip(const std::vector<cv::Mat>& images, const std::vector<CameraSensor>& cameras, int height);

// ---- LiDAR ----

enum class PointColoring { kClass, kHeight, kIntensity };
PointColoring parse_point_coloring(const std::string& s);  ///< "class" | "height" | "intensity"

/// Colours for points: class -> the class set's palette; height -> turbo colour map over
/// [z_min_m, z_max_m] of the ego-frame z; intensity -> turbo over [0, 1].
std::vector<Rgb> color_points(const std::vector<Eigen::Vector3f>& xyz_ego_m, const std::vector<uint8_t>& labels,
                              const std::vector<float>& intensity, PointColoring mode, const ClassSet& classes,
                              double z_min_m, double z_max_m);
/// Turbo colour map (OpenCV's) at t in [0, 1] (clamped).
Rgb turbo(double t);

/// Points from the LiDAR frame to the ego frame: p_ego = T_ego_from_rig * T_ego_from_lidar * p_lidar.
std::vector<Eigen::Vector3f> lidar_to_ego(const std::vector<Eigen::Vector3f>& xyz_lidar_m,
                                          const Transform& T_ego_from_lidar, const Transform& T_ego_from_rig);

/// Draws ego-frame points into a camera image through the distorted camera model
/// (CameraModel::project, so points beyond the model's valid field of view are dropped).
/// T_ego_from_cam is the rig extrinsic of that camera, T_ego_from_rig the frame's head tilt.
/// Points are coloured by depth along the optical axis (turbo over [0, max_depth_m]) unless `colors`
/// is given; far points are drawn first so near ones stay on top. Returns the number drawn.
size_t draw_points_in_image(cv::Mat& bgr, const CameraModel& model, const Transform& T_ego_from_cam,
                            const Transform& T_ego_from_rig, const std::vector<Eigen::Vector3f>& xyz_ego_m,
                            const std::vector<Rgb>* colors = nullptr, double max_depth_m = 20.0, int radius_px = 2);

}  // namespace hocc::render
