// The ground-truth annotation pipeline (docs/ANNOTATION.md): from a clip's LiDAR sweeps, point
// labels, boxes and poses to one labels.npz per frame (semantics, mask_lidar, mask_camera).
//
//   Pass 1, per frame (in parallel, merged in frame order so the result is deterministic):
//     - motion compensation: point i, captured at t_i (s from the frame timestamp), is mapped to
//       the world with T_world_from_ego(t) * T_ego_from_rig(t) * T_ego_from_lidar, ego pose and
//       head tilt interpolated (hocc::interpolate) between this frame and the neighbouring frame
//       on the side of t (held constant beyond the first / last frame). Poses are evaluated on a
//       0.2 ms time lattice (error <= 0.1 ms of motion: < 1 mm at walking speed).
//     - split: a point inside a box (grown by box_margin_m; box pose in the world interpolated at
//       t between neighbouring frames holding the same box id) is the object's, except in a
//       special-posture box, where only points whose label is the box's class are; the rest static.
//     - static points -> one world-frame CellCloud (cells of cell_fraction * voxel, label counts
//       kept); dynamic points -> a CellCloud per object id in its box frame.
//     - mask_lidar: DDA from the sensor origin at t_i to each return, in this frame's ego frame.
//   Pass 2, per frame (in parallel): static cells -> ego frame of the frame; each box's object
//     cells pasted at the box pose of the frame; majority vote per voxel (voxelize.h: the lower
//     class id wins a tie); mask_camera by ray casting from every rig camera (visibility.h);
//     labels.npz written atomically.
//
// The robot's own body: LiDAR points labelled kEgoBodyLabel (254) are dropped before everything
// above (no accumulation, no mask_lidar ray), and a camera ray whose pixel is set in the frame's
// self-mask (Dataset::read_self_mask) marks nothing in mask_camera.
//
// Bad input: the dataset reader rejects missing poses, NaN / non-positive boxes and NaN points
// (InputError naming the file, i.e. clip and frame). Here: a frame without points, or whose points
// all lie outside the LiDAR's range ([min_range / 2, max_range + 1 m]: zeros and far outliers),
// is annotated from the other frames with an empty mask_lidar and a warning; out-of-range points
// are dropped with a warning; a box id that changes class within a clip is an InputError.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/occupancy.h"
#include "core/progress.h"
#include "data/annotate/align.h"
#include "data/dataset.h"

namespace hocc::annotate {

enum class PoseSource { kGroundTruth, kOdometry };
/// "gt" | "odometry"; InputError otherwise.
PoseSource parse_pose_source(const std::string& s);

struct AnnotateOptions {
  PoseSource poses = PoseSource::kGroundTruth;  ///< T_world_from_ego or T_world_from_ego_odom
  /// Accumulation cells (static map, objects) as a fraction of the voxel edge. A cell's points
  /// vote in the voxel of the cell's centroid, so a point can move by up to half a cell diagonal.
  double cell_fraction = 0.5;
  double box_margin_m = 0.05;  ///< boxes grown by this on every side to catch noisy surface points
  /// One camera ray per stride x stride pixels. 1 (every pixel) is the mask's definition: on the
  /// quick profile stride 4 (rays 0.5 deg apart) lost 14 pp of recall against the truly visible
  /// voxels for a ~1.7x faster annotation (docs/ANNOTATION.md, "Visibility masks").
  int camera_stride = 1;
  /// Motion alignment of the poses before accumulation (align.h); with poses: odometry.
  Alignment align = Alignment::kNone;
  AlignOptions align_options;
  int threads = 0;           ///< worker threads, 0 = all cores
  bool write_labels = true;  ///< write DATASET/<clip>/<frame>/labels.npz
};

struct ClipReport {
  std::string clip;
  size_t frames = 0;
  size_t frames_written = 0;
  uint64_t points = 0;               ///< read
  uint64_t points_static = 0;        ///< accumulated into the static map
  uint64_t points_dynamic = 0;       ///< accumulated into an object
  uint64_t points_out_of_range = 0;  ///< dropped: outside the LiDAR's range
  uint64_t points_body = 0;          ///< dropped: returns from the robot's own body (kEgoBodyLabel)
  uint64_t points_uncovered = 0;     ///< static points that no frame's grid can contain (not kept)
  /// Points whose `instance` is a box id of the clip but that lie in none of the frame's boxes
  /// (accumulated as static: a box too tight or missing smears them; a data-quality figure).
  uint64_t points_stray = 0;
  size_t static_cells = 0;
  size_t objects = 0;
  uint64_t occupied_voxels = 0;  ///< summed over frames
  double seconds_pass1 = 0, seconds_pass2 = 0;
  std::vector<std::string> warnings;  ///< "clip/frame: what", in frame order
  AlignReport alignment;              ///< filled with align: icp
  /// With poses: odometry and ground-truth poses in the dataset: the error of the raw odometry
  /// and (with an alignment) of the aligned poses against them.
  std::optional<PoseErrorStats> odometry_error, aligned_error;
};

/// Called once per frame after it is written (from worker threads, one call at a time, in no
/// particular order), with the frame's index in the clip and its labels.
using FrameCallback = std::function<void(size_t frame_index, const OccupancyFrame& labels)>;

/// Throws InputError for an option out of its range (annotate_clip checks them too; a caller
/// checks them before it touches any output).
void check_annotate_options(const AnnotateOptions& opt);

/// Annotates one clip of `ds`. `progress`, when given, advances by one per frame and pass
/// (2 x frames in total).
ClipReport annotate_clip(const Dataset& ds, const std::string& clip, const AnnotateOptions& opt,
                         const FrameCallback& on_frame = {}, Progress* progress = nullptr);

}  // namespace hocc::annotate
