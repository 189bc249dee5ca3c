// FB-OCC-style camera-only occupancy baseline (models.md sections 8 and 13.5): the LSS camera
// branch (baselines/lss.h) with BEVDepth-style depth supervision; the forward projection pools
// depth x context into a 3D volume (Z kept, lss_pool_3d) on voxels of voxel_stride dataset voxels;
// the backward projection refines a BEV of the volume's XY with one BEVFormer-lite layer
// (deformable self-attention, depth-aware spatial cross-attention into the context features,
// FFN) and re-adds it to every Z slab; the temporal voxel history (past volumes warped in the
// plane, models.md 4); CustomResNet3D + FPN3D + the FB-OCC occupancy head (baselines/voxel3d.h).
//
// Depth-aware cross-attention: each BEV query has A anchors (its cell centre at the z_anchors_m
// heights); the attention weights of anchor a's points in camera n are multiplied by the camera's
// predicted probability (bilinear at the anchor's projection) of the bin of the anchor's distance
// from the camera centre (hocc's LSS bins are distances along the unit ray), so anchors in free
// or occluded space contribute little.
//
// The depth net is LSS's 1x1 head (optionally after Conv3x3 blocks, depth_encoder) or, with
// depth_net: {type: cm}, the reference's camera-aware CM_DepthNet (baselines/depth_net.h).
// Simplified against the reference: at most 3 past frames, without
// FB-OCC's per-frame time channel and per-frame conv; the history warp is planar (yaw and
// translation; the ego frame is gravity-aligned, models.md 4.2); no image or BEV augmentation beyond
// what FrameBatch carries.
//
// Config keys (configs/models/fbocc_small.yaml):
//   model: fbocc              seed: 0           modality: camera (the only choice)
//   projection, image_size, image_backbone, fpn, depth, context_channels (C), depth_encoder,
//   depth_net:                the LSS camera branch (baselines/lss.h; depth.loss_weight default 1.0)
//   voxel_stride: 2 | 4 | 8   volume voxel = voxel_stride x dataset voxel on every axis (default 4)
//   output_stride: 1 | 2 | 4  logits grid; voxel_stride / 2 must be a multiple of it (the head's
//                             deblock doubles the volume; coarser than the output it is upsampled)
//   past_frames: 0..3         (default 2)
//   backward_projection: {heads (4), points_per_anchor (2), z_anchors_m (A heights, ego z, metres;
//                         default 4 slab centres of the grid's z range), self_points (4),
//                         ffn_channels (default 4 C), dropout (0.1)}
//   voxel_encoder: VoxelEncoderConfig    head: {channels}   (baselines/voxel3d.h)
#pragma once

#include "baselines/lss.h"
#include "baselines/voxel3d.h"
#include "models/attention.h"

namespace hocc::baselines {

struct BackwardProjectionConfig {
  models::CrossAttnConfig cross;  ///< channels = C, levels = 1 (the context features)
  int64_t self_points = 4;
  int64_t ffn_channels = 0;  ///< 0 = 4 C
  double dropout = 0.1;
};

struct FbOccConfig {
  LssCameraConfig camera;
  int64_t past_frames = 2;
  int64_t output_stride = 1;
  int64_t voxel_stride = 4;
  BackwardProjectionConfig backward;
  VoxelEncoderConfig encoder;
  int64_t head_channels = 32;
  static FbOccConfig from_config(const ConfigNode& node, const models::ModelContext& ctx);
};

/// Per (camera, anchor): the predicted probability that the anchor's pixel sees a surface at the
/// anchor's distance.
///   depth       [BN, D, fH, fW] depth distribution; feature pixel (i, j) is the input-image pixel
///               (j (W_in - 1) / (fW - 1), i (H_in - 1) / (fH - 1)) as the LSS frustum (models.md 3.2)
///   uv          [B, N, Q, 2] anchor projections, input-image pixels (CameraProjection::uv)
///   distance_m  [B, N, Q] anchor distance from each camera centre, metres
///   bins_m      [D] bin centres along the ray (LssCamera::bins()), evenly spaced
/// The distance's nearest bin (clamped to [0, D - 1]), its probability sampled bilinearly on the
/// feature grid (0 outside it). Returns [B, N, Q] in depth's dtype.
torch::Tensor depth_at_anchors(const torch::Tensor& depth, const torch::Tensor& uv, const torch::Tensor& distance_m,
                               const torch::Tensor& bins_m, int64_t W_in, int64_t H_in);

/// The backward projection ("BEVFormer-lite", models.md 8.2) on the volume's XY grid: queries =
/// learned embedding + the volume's mean over Z + BevPosition; one layer self_attn (deformable,
/// on the BEV), LayerNorm, depth-aware SCA into the context features, LayerNorm, FFN C -> ffn ->
/// C (ReLU), LayerNorm; each sub-layer with a residual.
struct BackwardProjectionImpl : torch::nn::Module {
  BackwardProjectionImpl(const BackwardProjectionConfig& cfg, int64_t channels, const models::BevGrid& grid);
  /// lss_bev [B, C, X, Y]; context [BN, C, fH, fW]; proj of anchors() (Q = X Y A); anchor_weight
  /// [B, N, Q] (depth_at_anchors) -> refined BEV [B, C, X, Y].
  torch::Tensor forward(const torch::Tensor& lss_bev, const torch::Tensor& context,
                        const models::CameraProjection& proj, int64_t num_cams, const torch::Tensor& anchor_weight);
  torch::Tensor embedding;  ///< [1, C, X, Y]
  models::BevPosition position{nullptr};
  models::BevSelfAttention self_attn{nullptr};
  models::SpatialCrossAttention cross_attn{nullptr};
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr}, norm3{nullptr};
  torch::nn::Linear ffn1{nullptr}, ffn2{nullptr};
  torch::nn::Dropout drop{nullptr};
};
TORCH_MODULE(BackwardProjection);

class FbOccImpl : public LssBaseline {
 public:
  FbOccImpl(const FbOccConfig& cfg, const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  /// The volume's XY cells (voxel_stride x dataset voxel) and its number of Z slabs.
  const models::BevGrid& voxel_grid() const { return grid_; }
  int64_t voxel_z() const { return nz_; }

 private:
  FbOccConfig cfg_;
  models::BevGrid grid_;
  int64_t nz_ = 0;
  torch::Tensor anchors_;  ///< [X Y A, 3] ego-frame anchor points (buffer)
  BackwardProjection backward_{nullptr};
  ConvNorm3d history_fuse_{nullptr};
  ResNet3D encoder_{nullptr};
  FPN3D neck_{nullptr};
  FbOccHead head_{nullptr};
};

/// Registers "fbocc" (FB-OCC) with the model registry (called by register_baselines()).
void register_fbocc();

}  // namespace hocc::baselines
