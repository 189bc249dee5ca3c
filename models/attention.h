// Multi-scale deformable attention on grid_sample (models.md section 6) and the spatial
// cross-attention from LiDAR BEV queries to the camera feature maps with the DeepFusion-style
// fusion of HumanoidOcc (section 7).
#pragma once

#include "models/common.h"
#include "models/geometry.h"

namespace hocc::models {

/// The Deformable-DETR core (ms_deform_attn_core_pytorch) on grid_sample: one call per level,
/// heads folded into the batch, all (query, point) pairs in the grid.
///   values     per level l: [Bv, M, D, H_l, W_l] (M heads of D channels)
///   loc        [Bv, Lq, M, L, P, 2] sampling locations in [0, 1] (x right, y down, image extent)
///   weights    [Bv, Lq, M, L, P] attention weights
/// Returns [Bv, Lq, M * D]. Locations outside the map sample zeros (padding_mode zeros,
/// align_corners false).
torch::Tensor ms_deform_attn_core(const std::vector<torch::Tensor>& values, const torch::Tensor& loc,
                                  const torch::Tensor& weights);

struct CrossAttnConfig {
  int64_t channels = 128;  ///< query / value width C
  int64_t heads = 8;       ///< M
  int64_t levels = 2;      ///< L camera feature levels used (finest first)
  int64_t points_per_anchor = 2;
  std::vector<double> z_anchors_m{-1.2, -0.6, 0.0, 0.6};  ///< ego-frame heights of the reference points
  double dropout = 0.1;
  static CrossAttnConfig from_config(const ConfigNode& node);
};

/// Spatial cross-attention (BEVFormer SCA with pillar anchors): each BEV query cell has A anchors
/// (cell centre x z_anchors) projected into every camera; queries are re-batched per (sample,
/// camera) to only those with >= 1 valid anchor; anchor a samples its points around its own
/// projection on every level; invalid anchors get zero weight; results are summed over cameras
/// and divided by the number of cameras that see the query (>= 1); then Linear_o + dropout.
/// Cells no camera sees get 0.
/// Initialisation as Deformable DETR: offset weights 0 with the radial bias pattern, attention
/// weights and bias 0 (uniform), value / output projections xavier with zero bias.
struct SpatialCrossAttentionImpl : torch::nn::Module {
  SpatialCrossAttentionImpl(const CrossAttnConfig& cfg, int64_t value_in_channels);
  /// query     [B, C, X, Y] BEV queries (LiDAR features + position)
  /// cam_feats per level l: [B * N, C_in, H_l, W_l] camera features (image order b-major)
  /// proj      projection of the anchors, Q = X * Y * A points ordered (cell x-major, anchor fastest)
  /// anchor_weight [B, N, Q] float (proj's layout) or undefined: multiplies the softmaxed attention
  ///           weights of all of anchor a's points in camera n (FB-OCC's depth-aware weighting:
  ///           the predicted probability that the pixel's surface is at the anchor's distance),
  ///           so an anchor of weight 0 contributes nothing; the weights are not renormalised.
  ///           Undefined = weight 1 everywhere (the plain SCA).
  /// Returns [B, C, X, Y].
  torch::Tensor forward(const torch::Tensor& query, const std::vector<torch::Tensor>& cam_feats,
                        const CameraProjection& proj, int64_t num_cams, const torch::Tensor& anchor_weight = {});
  /// Ego-frame anchor points of the grid: [X * Y * A, 3].
  torch::Tensor anchors(const BevGrid& grid) const;

  CrossAttnConfig cfg;
  torch::nn::Conv2d value_conv{nullptr};  ///< shared 1x1 over the levels: C_in -> C
  torch::nn::Linear value_proj{nullptr}, offsets{nullptr}, attn{nullptr}, out_proj{nullptr};
  torch::nn::Dropout drop{nullptr};
};
TORCH_MODULE(SpatialCrossAttention);

/// Deformable self-attention on a BEV map (mmcv MultiScaleDeformableAttention with one level, as
/// BEVFormer's and FB-OCC's BEV encoder layer): each cell's query samples P points per head of the
/// projected map around its own centre (offsets in cells); no residual, no dropout (the caller's).
/// Same initialisation as SpatialCrossAttention.
struct BevSelfAttentionImpl : torch::nn::Module {
  BevSelfAttentionImpl(int64_t channels, int64_t heads, int64_t points);
  /// query [B, C, X, Y] (offsets and weights come from it), value [B, C, X, Y] (the map sampled)
  /// -> [B, C, X, Y].
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& value);
  int64_t heads, points;
  torch::nn::Linear value_proj{nullptr}, offsets{nullptr}, attn{nullptr}, out_proj{nullptr};
};
TORCH_MODULE(BevSelfAttention);

/// Learned row / column position embedding (mmdet LearnedPositionalEncoding): [1, C, X, Y] with
/// the first C/2 channels from the x row and the rest from the y column.
struct BevPositionImpl : torch::nn::Module {
  BevPositionImpl(int64_t channels, int64_t nx, int64_t ny);
  torch::Tensor forward() const;
  torch::Tensor row, col;
};
TORCH_MODULE(BevPosition);

}  // namespace hocc::models
