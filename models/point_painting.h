#pragma once
// Painted sweep voxels: the voxels that the current LiDAR sweep hits are classified from the image
// features where they project (PointPainting, Vora et al. 2020, on the output grid) and the
// per-voxel class scores are added to the head's logits there. The cross-attention lifts image
// features to a 0.2 m BEV plane and the head spreads them over height; a surface the sweep hits
// is where the first-hit metrics (RayIoU) and most scored voxels are, and there the image evidence
// can be read at the pixel that sees it. docs/MODELS.md, "Painted sweep voxels".

#include <torch/torch.h>

#include <vector>

#include "core/camera.h"
#include "core/grid.h"
#include "models/geometry.h"

namespace hocc::models {

/// The voxels of one sweep on an output grid.
struct SweepVoxels {
  torch::Tensor index;  ///< [M] int64, flat index (i * Y + j) * Z + k of the grid (x-major)
  torch::Tensor mean;   ///< [M, 4] float: mean x, y, z (frame of the points, metres) and intensity
  torch::Tensor label;  ///< [M] int64, the most frequent scored point label (ties -> lower id),
                        ///  -1 where no point is labelled; undefined without labels
};

/// Voxelises `points` [P, >= 4] (x, y, z metres in the grid's frame, intensity) on `g`; points
/// outside the grid are dropped. `labels` [P] (uint8 class ids, 255 = unlabelled) or undefined;
/// `free_id` / `ignore_id` labels do not vote. Voxels in ascending flat index (deterministic).
SweepVoxels sweep_voxels(const torch::Tensor& points, const torch::Tensor& labels, const GridSpec& g,
                         int64_t num_classes, int64_t free_id, int64_t ignore_id);

struct PaintingConfig {
  double aux = 1.0;             ///< weight of the cross-entropy of the voxel scores (training only)
  int64_t local_channels = 16;  ///< full-resolution image features (two 3x3 convolutions)
  int64_t hidden = 64;          ///< width of the per-voxel MLP
};

/// Per-voxel class scores from image features: for each voxel the features at its projection
/// (the input image, a full-resolution local feature map and the FPN level 0) are averaged over
/// the cameras that see it and, with the voxel's height, intensity and seen fraction, fed to a
/// two-layer MLP.
class PointPainterImpl : public torch::nn::Module {
 public:
  PointPainterImpl(int64_t fpn_channels, int64_t num_classes, const PaintingConfig& cfg);
  /// images [B * N, 3, H_in, W_in] (the network input), feats [B * N, C, h, w] (FPN level 0);
  /// voxels: B sweeps in the (augmented) ego frame; lidar_aug [B, 4, 4] or undefined (voxel means
  /// are mapped back before they are projected); cams / T_ego_from_cam / img_aug / W_in / H_in /
  /// mode as project_to_cameras. Returns B tensors [M_b, K] of scores.
  std::vector<torch::Tensor> forward(const torch::Tensor& images, const torch::Tensor& feats,
                                     const std::vector<SweepVoxels>& voxels, const torch::Tensor& lidar_aug,
                                     const std::vector<CameraModel>& cams, const torch::Tensor& T_ego_from_cam,
                                     const torch::Tensor& img_aug, int64_t W_in, int64_t H_in, ProjectionMode mode);

 private:
  torch::nn::Conv2d local1_{nullptr}, local2_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};
TORCH_MODULE(PointPainter);

/// logits [B, K, X, Y, Z] plus each sample's voxel scores at their voxels (autograd through both).
torch::Tensor add_voxel_scores(const torch::Tensor& logits, const std::vector<SweepVoxels>& voxels,
                               const std::vector<torch::Tensor>& scores);

/// Mean cross-entropy of the scores against the voxels' labels (label >= 0 only); a zero with a
/// graph when no voxel is labelled.
torch::Tensor voxel_score_loss(const std::vector<SweepVoxels>& voxels, const std::vector<torch::Tensor>& scores);

}  // namespace hocc::models
