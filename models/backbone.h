// Image backbone (ResNet family) and FPN neck, shared over the N cameras.
//
// ResNet: torchvision layout (stem, 4 stages of BasicBlock or Bottleneck, BN, no fc), depth and
// width from config, so ResNet-18/34/50 and the tiny CPU variant of models.md 13.2 are one class.
// Stage s (0-based) has stride 2^(s+2) with the standard stem: C2..C5 = strides 4, 8, 16, 32.
#pragma once

#include "models/common.h"

namespace hocc::models {

struct ResNetConfig {
  std::string block = "basic";                     ///< basic (ResNet-18/34) | bottleneck (ResNet-50)
  std::vector<int64_t> layers{2, 2, 2, 2};         ///< blocks per stage
  std::vector<int64_t> widths{64, 128, 256, 512};  ///< stage widths before the bottleneck expansion (x4)
  int64_t stem_channels = 64;
  int64_t stem_kernel = 7;                ///< 7 (torchvision) or 3 (tiny CPU variant); stride 2, then maxpool
  std::vector<int64_t> out_stages{2, 3};  ///< which stages to return (2 = C4, 3 = C5)

  /// Keys: depth (18 | 34 | 50 presets) or block + layers; widths; stem_channels; stem_kernel;
  /// out_stages. Unknown keys are errors.
  static ResNetConfig from_config(const ConfigNode& node);
  /// Output channels of stage s.
  int64_t stage_channels(int64_t s) const { return widths.at(s) * (block == "bottleneck" ? 4 : 1); }
};

struct ResNetImpl : torch::nn::Module {
  explicit ResNetImpl(const ResNetConfig& cfg);
  /// x: [B', 3, H, W] (B' = B * N images) -> the requested stage outputs, stage s as
  /// [B', stage_channels(s), H / 2^(s+2), W / 2^(s+2)] (ceil-rounded).
  std::vector<torch::Tensor> forward(const torch::Tensor& x);
  ResNetConfig cfg;
  ConvBNAct stem{nullptr};
  std::vector<torch::nn::Sequential> stages;
};
TORCH_MODULE(ResNet);

struct FPNConfig {
  int64_t out_channels = 256;
  int64_t num_outs = 2;  ///< outputs kept, finest first (1 = only the finest level)
  static FPNConfig from_config(const ConfigNode& node);
};

/// mmdet FPN: lateral 1x1 convs (bias), top-down nearest upsampling + add, 3x3 output convs (bias).
struct FPNImpl : torch::nn::Module {
  FPNImpl(const std::vector<int64_t>& in_channels, const FPNConfig& cfg);
  /// feats: finest first, level l [B', in_channels[l], H_l, W_l] -> num_outs levels
  /// [B', out_channels, H_l, W_l].
  std::vector<torch::Tensor> forward(const std::vector<torch::Tensor>& feats);
  FPNConfig cfg;
  std::vector<torch::nn::Conv2d> lateral, output;
};
TORCH_MODULE(FPN);

}  // namespace hocc::models
