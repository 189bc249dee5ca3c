// BEV encoder (BEVDet CustomResNet + FPN_LSS, models.md section 10), the Z-folded exact Conv3d
// replacement (section 14.3) and the HumanoidOcc channel-to-height head with its 3D block
// (section 11).
#pragma once

#include "models/common.h"

namespace hocc::models {

struct BevEncoderConfig {
  std::vector<int64_t> channels{64, 128, 256};  ///< stage widths (each stage stride 2)
  std::vector<int64_t> blocks{2, 2, 2};         ///< BasicBlocks per stage
  int64_t neck_mid = 512;                       ///< FPN_LSS inner width (2 * out in BEVDet)
  int64_t out_channels = 256;
  static BevEncoderConfig from_config(const ConfigNode& node);
};

/// CustomResNet (BasicBlocks; the first of each stage strides 2 with a 3x3 conv + bias shortcut)
/// + FPN_LSS: cat[stage 0, upsample x4 (bilinear, align_corners) of stage 2] -> ConvBNReLU3x3 ->
/// ConvBNReLU3x3 -> upsample x2 -> ConvBNReLU3x3 -> Conv1x1 (bias). Needs exactly 3 stages. The
/// upsamplings go to the exact sizes of stage 0 and of the input, so odd stage sizes work.
struct BevEncoderImpl : torch::nn::Module {
  BevEncoderImpl(int64_t in_channels, const BevEncoderConfig& cfg);
  /// x [B, in, X, Y] (X, Y even) -> [B, out_channels, X, Y]
  torch::Tensor forward(const torch::Tensor& x);
  BevEncoderConfig cfg;
  std::vector<torch::nn::Sequential> stages;
  ConvBNAct n1{nullptr}, n2{nullptr}, n3{nullptr};
  torch::nn::Conv2d n4{nullptr};
};
TORCH_MODULE(BevEncoder);

/// Conv3d with kernel (kz, k, k) on volumes [B, C, Z, X, Y], computed as ONE Conv2d over the
/// Z-folded batch [B*Z, C, X, Y] with kz*C_out outputs followed by a shifted sum along Z:
///   out[z] = sum_k y[z*s - p + k, k]   (p = kz / 2, terms outside [0, Z) are 0)
/// Exactly torch::conv3d (same weight layout [C_out, C_in, kz, k, k], padding (kz/2, k/2, k/2),
/// stride s on all three axes), but on libtorch's fast 2D path instead of slow_conv3d.
struct Conv3dZFoldImpl : torch::nn::Module {
  Conv3dZFoldImpl(int64_t in, int64_t out, int64_t kz, int64_t k, int64_t stride = 1, bool bias = true);
  /// x [B, C_in, Z, X, Y] -> [B, C_out, Z', X', Y'] with Z' = floor((Z + 2p - kz) / s) + 1, etc.
  torch::Tensor forward(const torch::Tensor& x);
  int64_t in, out, kz, k, stride;
  torch::Tensor weight, bias;  ///< [C_out, C_in, kz, k, k], [C_out] (undefined without bias)
};
TORCH_MODULE(Conv3dZFold);

struct OccHeadConfig {
  int64_t height_channels = 32;  ///< C_h: channels per height bin after channel-to-height
  int64_t z_bins = 24;           ///< Z of the output volume
  int64_t blocks3d = 1;          ///< Conv3d 3x3x3 + BN3d + ReLU blocks
  int64_t c2h_kernel = 3;        ///< kernel of the channel-to-height Conv2d (1 or 3)
  /// Set by the model, not read from the config: BEV cells per output voxel along x and y (the
  /// volume features are upsampled bilinearly by this factor after channel-to-height), and the
  /// channels of an extra 3D input concatenated to the volume before the 3D blocks.
  int64_t upsample = 1;
  int64_t extra_channels = 0;
  static OccHeadConfig from_config(const ConfigNode& node);
};

/// Conv(C_bev -> C_h * Z) -> [bilinear upsampling in x, y by `upsample`] -> view [B, C_h, Z, X, Y]
/// (channel = c * Z + z) -> [cat extra] -> blocks3d x (Z-folded Conv3d 3x3x3 + BN3d + ReLU) ->
/// Z-folded Conv3d 1x1x1 -> K. With extra channels, a 1x1x1 map of them is also added to the
/// logits (zero at initialisation): a direct path that lets the sweep's occupancy reach the output
/// from the first step, the rest of the head learning only what to change.
struct ChannelToHeightHeadImpl : torch::nn::Module {
  ChannelToHeightHeadImpl(int64_t in_channels, int64_t num_classes, const OccHeadConfig& cfg);
  /// x [B, C_bev, X / upsample, Y / upsample]; extra [B, extra_channels, Z, X, Y] on the output
  /// grid (undefined when extra_channels is 0) -> logits [B, K, X, Y, Z]
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& extra = {});
  OccHeadConfig cfg;
  torch::nn::Conv2d c2h{nullptr};
  std::vector<Conv3dZFold> convs;
  std::vector<torch::nn::BatchNorm3d> bns;
  Conv3dZFold cls{nullptr};
  Conv3dZFold extra_cls{nullptr};  ///< extra channels -> logits, 1x1x1, zero-initialised (residual)
};
TORCH_MODULE(ChannelToHeightHead);

}  // namespace hocc::models
