// Motion alignment of odometry poses (docs/ANNOTATION.md, "Motion alignment"): each frame's
// static LiDAR points are registered against the map of the frames before it with Open3D's
// point-to-plane ICP (coarse-to-fine voxel sizes, Tukey kernel), starting from the previous
// aligned pose moved by the odometry increment. A frame whose registration fails (low fitness
// or a correction larger than the thresholds) keeps that start pose and is listed.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/transform.h"

namespace hocc::annotate {

enum class Alignment { kNone, kIcp };
/// "none" | "icp"; InputError otherwise.
Alignment parse_alignment(const std::string& s);

struct AlignOptions {
  std::vector<double> voxel_sizes_m = {0.4, 0.2, 0.1};  ///< ICP scales, coarse to fine (metres)
  double max_correspondence = 2.0;                      ///< correspondence distance = this x the scale's voxel size
  double tukey = 1.0;                                   ///< Tukey kernel constant = this x the scale's voxel size
  int iterations = 30;                                  ///< ICP iterations per scale
  double min_fitness = 0.3;                             ///< inlier share at the finest scale below which a frame fails
  double max_jump_m = 0.3;                              ///< correction of the start pose above which a frame fails
  double max_jump_deg = 5.0;
  double normal_radius = 3.0;  ///< map normals: hybrid search radius = this x voxel, 30 neighbours
};

/// InputError unless voxel_sizes_m holds 0.01..2 m, strictly decreasing (coarse to fine).
void check_align_options(const AlignOptions& opt);

struct AlignReport {
  std::vector<double> fitness;       ///< per frame, at the finest scale (frame 0: 1)
  std::vector<double> rmse_m;        ///< inlier RMSE per frame (frame 0: 0)
  std::vector<size_t> failed;        ///< frames that kept their start pose
  std::vector<std::string> reasons;  ///< why, aligned with `failed`
  double seconds = 0;
};

/// Aligned T_world_from_ego for every frame.
///   static_ego   per frame, the frame's static points (dynamic objects removed, motion
///                compensated) in its own ego frame, metres
///   odometry     per frame, T_world_from_ego from odometry; frame 0 keeps its pose (the map's
///                origin), the others are registered in order
/// Deterministic: Open3D's ICP on one thread of this call (no random sampling).
std::vector<Transform> align_poses(const std::vector<std::vector<Eigen::Vector3d>>& static_ego,
                                   const std::vector<Transform>& odometry, const AlignOptions& opt,
                                   AlignReport* report = nullptr);

/// Pose error of `poses` against `truth`, both relative to their frame 0 (a constant offset of
/// the whole trajectory is no error: labels live in each frame's ego frame).
struct PoseErrorStats {
  double trans_median_m = 0, trans_p95_m = 0, trans_max_m = 0;
  double yaw_median_deg = 0, yaw_p95_deg = 0, yaw_max_deg = 0;
};
PoseErrorStats pose_error(const std::vector<Transform>& poses, const std::vector<Transform>& truth);

}  // namespace hocc::annotate
