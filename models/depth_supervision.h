// BEVDepth-style depth supervision of an LSS depth head (models.md 3.5): the LiDAR points projected
// into each camera give, per feature cell of the frustum, the distance of the nearest point; the
// softmax over distance bins is trained against its one-hot bin with a binary cross-entropy over
// the cells that have a point. Used by the BEVDet baseline (and the coming FB-Occ / BEVFusion).
#pragma once

#include <torch/torch.h>

#include <vector>

#include "core/camera.h"
#include "core/grid.h"
#include "models/geometry.h"

namespace hocc::models {

/// Distance bins along the unit ray: bin k has centre min_m + k * step_m, k = 0..bins-1 (the
/// LSS lift places bin k's point at exactly that distance).
struct DepthBins {
  double min_m = 0.3, step_m = 0.5;
  int64_t bins = 28;
};

/// Target bin of every frustum cell: [B * N, fH, fW] int64, 0 where no LiDAR point falls into the
/// cell or its nearest point lies outside the bins, else 1 + the bin whose centre is nearest to the
/// cell's nearest point distance (BEVDepth's patch minimum; its 1-based "0 = background" coding).
///   points          B tensors [P_b, >= 3] float, (augmented) ego frame, metres
///   lidar_aug       [B, 4, 4] augmented ego <- true ego, or undefined: points are mapped back
///                   before they are projected (InverseAug)
///   cams / T_ego_from_cam / img_aug / W_in / H_in / mode: as project_to_cameras (geometry.h)
///   fW, fH          the frustum: cell (i, j) is the input pixel (j (W_in-1)/(fW-1), i (H_in-1)/(fH-1));
///                   a projected point belongs to the nearest one
/// Distances are from the camera centre (|p_cam|, metres), as the bins are along the ray.
torch::Tensor lidar_depth_bins(const std::vector<torch::Tensor>& points, const torch::Tensor& lidar_aug,
                               const std::vector<CameraModel>& cams, const torch::Tensor& T_ego_from_cam,
                               const torch::Tensor& img_aug, int64_t W_in, int64_t H_in, int64_t fW, int64_t fH,
                               const DepthBins& bins, ProjectionMode mode);

/// Target bin of every frustum cell from the ground-truth occupancy (dense: every cell whose ray
/// meets an occupied voxel, where LiDAR gives only the cells its beams hit). Each cell's ray is
/// sampled every `sample_m` metres over the distances that round to a bin; the first sample in a
/// voxel that is neither free nor ignored gives the distance, coded as lidar_depth_bins does. A ray
/// that meets an ignored voxel (outside the label mask) first, or leaves the grid, or has no ray
/// (`valid` false) gets 0 (no target).
///   labels      [B, X, Y, Z] integer class ids on `grid` ((augmented) ego frame, as the
///               training target of the occupancy loss)
///   points_ego  [B, N, D, P = fH * fW, 3] double: bin k of each cell ray at distance
///               bins.min_m + k * bins.step_m, (augmented) ego frame, metres (LssCamera's lift)
///   valid       [B, N, P] bool
/// Returns [B * N, fH, fW] int64.
torch::Tensor occupancy_depth_bins(const torch::Tensor& labels, const GridSpec& grid, int64_t free_id,
                                   int64_t ignore_id, const torch::Tensor& points_ego, const torch::Tensor& valid,
                                   int64_t fW, int64_t fH, const DepthBins& bins, double sample_m = 0.05);

/// sum over bins of BCE(depth_prob, onehot(target - 1)) over the cells with target > 0, divided by
/// their count (models.md 3.5, unweighted). depth_prob [B * N, D, fH, fW] softmax probabilities;
/// target as lidar_depth_bins. A zero that keeps the graph when no cell has a point.
torch::Tensor depth_bce_loss(const torch::Tensor& depth_prob, const torch::Tensor& target);

}  // namespace hocc::models
