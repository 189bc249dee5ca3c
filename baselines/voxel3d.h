// The 3D voxel stages of FB-OCC (models.md 8.3): CustomResNet3D of BasicBlock3D, FPN3D and the
// occupancy head with its deblock and soft-weighted multi-level sum. Every 3D convolution is the
// Z-folded exact replacement of Conv3d (models/bev.h, models.md 14.3): libtorch's Conv3d runs on
// its slow path on CPU.
//
// Volumes are [B, C, Z, X, Y] (models/common.h): Z = height slabs, X = ego x cells, Y = ego y cells.
//
// Config keys (inside the model's `network` section):
//   voxel_encoder: {channels: [w0, w1, ...] (1..4 stages), strides: [1 | 2, ...], blocks, fpn_channels}
//   head: {channels}   C' of the head (the deblock's output width; the predictor's hidden is C' / 2)
#pragma once

#include "models/bev.h"

namespace hocc::baselines {

/// GroupNorm groups for C channels: 32 as FB-OCC's GN(32) where C allows, else the largest
/// divisor of C below 32 (gcd(32, C)), so calibrated widths such as 304 and 152 work.
int64_t group_norm_groups(int64_t channels);

/// Z-folded Conv3d (k x k x k, stride, no bias) + BatchNorm3d or GroupNorm + optional ReLU.
struct ConvNorm3dImpl : torch::nn::Module {
  enum class Norm { kBatch, kGroup };
  ConvNorm3dImpl(int64_t in, int64_t out, int64_t k, int64_t stride, Norm norm, bool relu = true);
  /// x [B, in, Z, X, Y] -> [B, out, Z', X', Y'] (Z' = ceil(Z / stride) etc. for odd k)
  torch::Tensor forward(const torch::Tensor& x);
  models::Conv3dZFold conv{nullptr};
  torch::nn::BatchNorm3d bn{nullptr};
  torch::nn::GroupNorm gn{nullptr};
  bool relu;
};
TORCH_MODULE(ConvNorm3d);

struct VoxelEncoderConfig {
  std::vector<int64_t> channels{32, 64, 128};  ///< stage widths; the stem maps C -> channels[0]
  std::vector<int64_t> strides{1, 2, 2};       ///< stride of each stage's first block (all three axes)
  int64_t blocks = 1;                          ///< BasicBlock3D per stage
  int64_t fpn_channels = 64;                   ///< FPN3D width F
  static VoxelEncoderConfig from_config(const ConfigNode& node);
};

/// CustomResNet3D: stem 1x1x1 C -> w0 + BN3d + ReLU, then per stage `blocks` BasicBlock3D
/// (3x3x3 conv + BN3d + ReLU, 3x3x3 conv + BN3d, + shortcut, ReLU; the shortcut is a strided
/// 1x1x1 conv + BN3d where the shape changes).
struct ResNet3DImpl : torch::nn::Module {
  ResNet3DImpl(int64_t in_channels, const VoxelEncoderConfig& cfg);
  /// x [B, C, Z, X, Y] -> one volume per stage, finest first.
  std::vector<torch::Tensor> forward(const torch::Tensor& x);
  ConvNorm3d stem{nullptr};
  std::vector<torch::nn::Sequential> stages;
};
TORCH_MODULE(ResNet3D);

/// FPN3D: per level a 1x1x1 lateral -> F + GN + ReLU; top-down, each coarser level resized
/// trilinearly to the exact size of the finer one and added; then per level 3x3x3 conv + GN + ReLU.
struct FPN3DImpl : torch::nn::Module {
  FPN3DImpl(const std::vector<int64_t>& in_channels, int64_t out_channels);
  /// levels [B, C_l, Z_l, X_l, Y_l], finest first -> the same sizes with F channels.
  std::vector<torch::Tensor> forward(const std::vector<torch::Tensor>& levels);
  std::vector<ConvNorm3d> laterals, outs;
};
TORCH_MODULE(FPN3D);

/// ConvTranspose3d(in -> out, kernel 2, stride 2, no bias), computed as a 1x1x1 conv to 8 out
/// channels and a 3D pixel shuffle (much faster on CPU than conv_transpose3d):
///   out[c, 2z + a, 2x + b, 2y + d] = sum_i x[i, z, x, y] weight[i, c, a, b, d].
struct Deconv3dK2Impl : torch::nn::Module {
  Deconv3dK2Impl(int64_t in, int64_t out);
  /// x [B, in, Z, X, Y] -> [B, out, 2Z, 2X, 2Y]
  torch::Tensor forward(const torch::Tensor& x);
  int64_t in, out;
  torch::Tensor weight;  ///< [in, out, 2, 2, 2]: torch::conv_transpose3d's layout
};
TORCH_MODULE(Deconv3dK2);

/// FB-OCC's OccHead: the deblock (Deconv3dK2 F -> C' + GN + ReLU) of level 0 and per level a
/// 3x3x3 conv F -> C' + GN + ReLU; soft weights from the deblock output (1x1x1 C' -> C'/2 + GN +
/// ReLU -> 1x1x1 -> levels + 1, softmax over them); every output resized trilinearly to the
/// deblock size and summed with its weight; predictor 1x1x1 C' -> C'/2 + GN + ReLU -> 1x1x1 -> K.
struct FbOccHeadImpl : torch::nn::Module {
  FbOccHeadImpl(int64_t fpn_channels, int64_t levels, int64_t channels, int64_t num_classes);
  /// levels [B, F, Z_l, X_l, Y_l] finest first -> logits [B, K, 2 Z_0, 2 X_0, 2 Y_0]
  torch::Tensor forward(const std::vector<torch::Tensor>& levels);
  Deconv3dK2 deblock{nullptr};
  torch::nn::GroupNorm deblock_norm{nullptr};
  std::vector<ConvNorm3d> level_convs;
  ConvNorm3d weight_hidden{nullptr}, pred_hidden{nullptr};
  models::Conv3dZFold weight_out{nullptr}, pred_out{nullptr};
};
TORCH_MODULE(FbOccHead);

}  // namespace hocc::baselines
