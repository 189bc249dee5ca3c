#pragma once
// Auxiliary point-label losses: the annotated LiDAR points supervise intermediate features
// directly (a dense, cheap semantic signal that reaches the image backbone without passing
// through the cross-attention, the BEV encoder and the head first). docs/MODELS.md, "Auxiliary
// point-label losses".

#include <torch/torch.h>

#include <vector>

#include "core/camera.h"
#include "models/geometry.h"

namespace hocc::models {

/// Evenly spaced indices of at most `max_points` points whose label is a scored class (neither
/// `ignore_id` nor `free_id`); deterministic (no random draw), so runs repeat bit for bit.
torch::Tensor labelled_point_subset(const torch::Tensor& labels, int64_t max_points, int64_t free_id,
                                    int64_t ignore_id);

/// Cross-entropy of a linear classifier on image features sampled where the labelled points
/// project, averaged over every (point, camera) pair that sees the point.
///   feats           [B * N, C, h, w] image features (any stride: the sample is bilinear on the
///                   normalised image position), cameras in rig order
///   classifier      Linear(C, K)
///   points          B tensors [P_b, >= 3] float, (augmented) ego frame, metres
///   labels          B tensors [P_b] class ids aligned with points
///   lidar_aug       [B, 4, 4] augmented ego <- true ego, or undefined: points are mapped back
///                   before they are projected (InverseAug)
///   cams / T_ego_from_cam / img_aug / W_in / H_in / mode: as project_to_cameras
/// Returns a scalar (0 with a graph when no point is seen).
torch::Tensor image_point_label_loss(const torch::Tensor& feats, torch::nn::Linear& classifier,
                                     const std::vector<torch::Tensor>& points, const std::vector<torch::Tensor>& labels,
                                     const torch::Tensor& lidar_aug, const std::vector<CameraModel>& cams,
                                     const torch::Tensor& T_ego_from_cam, const torch::Tensor& img_aug, int64_t W_in,
                                     int64_t H_in, ProjectionMode mode, int64_t max_points, int64_t free_id,
                                     int64_t ignore_id);

/// The same on a BEV feature map [B, C, X, Y] (layout of models/common.h) sampled at each labelled
/// point's (x, y) cell; points outside the BEV plane are skipped.
torch::Tensor bev_point_label_loss(const torch::Tensor& bev, torch::nn::Linear& classifier,
                                   const std::vector<torch::Tensor>& points, const std::vector<torch::Tensor>& labels,
                                   const BevGrid& grid, int64_t max_points, int64_t free_id, int64_t ignore_id);

}  // namespace hocc::models
