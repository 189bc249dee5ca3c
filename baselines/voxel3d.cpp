#include "baselines/voxel3d.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/config.h"

namespace hocc::baselines {

namespace F = torch::nn::functional;
namespace nn = torch::nn;
using Norm = ConvNorm3dImpl::Norm;

namespace {

torch::Tensor resize_like(const torch::Tensor& x, const torch::Tensor& like) {
  if (x.sizes().slice(2).equals(like.sizes().slice(2))) return x;
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{like.size(2), like.size(3), like.size(4)})
                               .mode(torch::kTrilinear)
                               .align_corners(false));
}

struct BasicBlock3DImpl : nn::Module {
  BasicBlock3DImpl(int64_t in, int64_t out, int64_t stride) {
    c1 = register_module("c1", ConvNorm3d(in, out, 3, stride, Norm::kBatch));
    c2 = register_module("c2", ConvNorm3d(out, out, 3, 1, Norm::kBatch, false));
    if (stride != 1 || in != out) down = register_module("down", ConvNorm3d(in, out, 1, stride, Norm::kBatch, false));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return torch::relu(c2->forward(c1->forward(x)) + (down ? down->forward(x) : x));
  }
  ConvNorm3d c1{nullptr}, c2{nullptr}, down{nullptr};
};
TORCH_MODULE(BasicBlock3D);

}  // namespace

int64_t group_norm_groups(int64_t channels) { return std::gcd<int64_t>(32, channels); }

ConvNorm3dImpl::ConvNorm3dImpl(int64_t in, int64_t out, int64_t k, int64_t stride, Norm norm, bool relu_)
    : relu(relu_) {
  conv = register_module("conv", models::Conv3dZFold(in, out, k, k, stride, false));
  if (norm == Norm::kBatch) bn = register_module("bn", nn::BatchNorm3d(out));
  else gn = register_module("gn", nn::GroupNorm(nn::GroupNormOptions(group_norm_groups(out), out)));
}

torch::Tensor ConvNorm3dImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = conv->forward(x);
  y = bn ? bn->forward(y) : gn->forward(y);
  return relu ? torch::relu(y) : y;
}

VoxelEncoderConfig VoxelEncoderConfig::from_config(const ConfigNode& node) {
  VoxelEncoderConfig c;
  if (node.has("channels")) c.channels = models::get_int_list(node, "channels");
  if (node.has("strides")) c.strides = models::get_int_list(node, "strides");
  if (c.channels.empty() || c.channels.size() > 4) node.fail_key("channels", "expected 1 to 4 stage widths");
  if (c.strides.size() != c.channels.size()) node.fail_key("strides", "needs one stride per stage (channels)");
  for (auto s : c.strides)
    if (s != 1 && s != 2) node.fail_key("strides", "each stride must be 1 or 2");
  for (auto w : c.channels)
    if (w < 1 || w > 4096) node.fail_key("channels", "widths must be in [1, 4096]");
  c.blocks = models::get_int_in(node, "blocks", c.blocks, 1, 8);
  c.fpn_channels = models::get_int_in(node, "fpn_channels", c.fpn_channels, 1, 4096);
  node.finish();
  return c;
}

ResNet3DImpl::ResNet3DImpl(int64_t in, const VoxelEncoderConfig& cfg) {
  stem = register_module("stem", ConvNorm3d(in, cfg.channels[0], 1, 1, Norm::kBatch));
  in = cfg.channels[0];
  for (size_t s = 0; s < cfg.channels.size(); ++s) {
    nn::Sequential seq;
    for (int64_t b = 0; b < cfg.blocks; ++b, in = cfg.channels[s])
      seq->push_back(BasicBlock3D(in, cfg.channels[s], b == 0 ? cfg.strides[s] : 1));
    stages.push_back(register_module("stage" + std::to_string(s), seq));
  }
}

std::vector<torch::Tensor> ResNet3DImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> out;
  torch::Tensor y = stem->forward(x);
  for (auto& st : stages) out.push_back(y = st->forward(y));
  return out;
}

FPN3DImpl::FPN3DImpl(const std::vector<int64_t>& in_channels, int64_t F) {
  for (size_t l = 0; l < in_channels.size(); ++l) {
    laterals.push_back(
        register_module("lateral" + std::to_string(l), ConvNorm3d(in_channels[l], F, 1, 1, Norm::kGroup)));
    outs.push_back(register_module("out" + std::to_string(l), ConvNorm3d(F, F, 3, 1, Norm::kGroup)));
  }
}

std::vector<torch::Tensor> FPN3DImpl::forward(const std::vector<torch::Tensor>& levels) {
  const size_t L = levels.size();
  std::vector<torch::Tensor> lat(L);
  for (size_t l = 0; l < L; ++l) lat[l] = laterals[l]->forward(levels[l]);
  // Top-down to the exact sizes (a stride-2 stage rounds odd sizes up: 25 -> 13).
  for (size_t l = L - 1; l > 0; --l) lat[l - 1] = lat[l - 1] + resize_like(lat[l], lat[l - 1]);
  for (size_t l = 0; l < L; ++l) lat[l] = outs[l]->forward(lat[l]);
  return lat;
}

Deconv3dK2Impl::Deconv3dK2Impl(int64_t in_, int64_t out_) : in(in_), out(out_) {
  // torch::nn::ConvTranspose3d's default init (kaiming_uniform, a = sqrt(5), fan_in from dim 1).
  weight = register_parameter("weight", torch::empty({in, out, 2, 2, 2}));
  nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
}

torch::Tensor Deconv3dK2Impl::forward(const torch::Tensor& x) {
  const int64_t B = x.size(0), Z = x.size(2), X = x.size(3), Y = x.size(4);
  // The 1x1x1 conv as a 1x1 Conv2d over [B, in, Z, X * Y]: output channel (c, a, b, d) row-major.
  torch::Tensor w = weight.reshape({in, out * 8}).t().reshape({out * 8, in, 1, 1});
  torch::Tensor y = F::conv2d(x.reshape({B, in, Z, X * Y}), w);              // [B, 8 out, Z, X Y]
  y = y.view({B, out, 2, 2, 2, Z, X, Y}).permute({0, 1, 5, 2, 6, 3, 7, 4});  // [B, out, Z, a, X, b, Y, d]
  auto& mc = models::MacCounter::get();
  if (mc.enabled()) mc.add(B * Z * X * Y * in * out * 8);
  return y.reshape({B, out, 2 * Z, 2 * X, 2 * Y});
}

FbOccHeadImpl::FbOccHeadImpl(int64_t F, int64_t levels, int64_t C, int64_t K) {
  deblock = register_module("deblock", Deconv3dK2(F, C));
  deblock_norm = register_module("deblock_norm", nn::GroupNorm(nn::GroupNormOptions(group_norm_groups(C), C)));
  for (int64_t l = 0; l < levels; ++l)
    level_convs.push_back(register_module("level" + std::to_string(l), ConvNorm3d(F, C, 3, 1, Norm::kGroup)));
  const int64_t h = std::max<int64_t>(1, C / 2);
  weight_hidden = register_module("weight_hidden", ConvNorm3d(C, h, 1, 1, Norm::kGroup));
  weight_out = register_module("weight_out", models::Conv3dZFold(h, levels + 1, 1, 1, 1, true));
  pred_hidden = register_module("pred_hidden", ConvNorm3d(C, h, 1, 1, Norm::kGroup));
  pred_out = register_module("pred_out", models::Conv3dZFold(h, K, 1, 1, 1, true));
}

torch::Tensor FbOccHeadImpl::forward(const std::vector<torch::Tensor>& levels) {
  TORCH_CHECK(levels.size() == level_convs.size(), "FbOccHead: expected ", level_convs.size(), " levels");
  std::vector<torch::Tensor> outs{torch::relu(deblock_norm->forward(deblock->forward(levels[0])))};
  for (size_t l = 0; l < levels.size(); ++l) outs.push_back(level_convs[l]->forward(levels[l]));
  torch::Tensor w = torch::softmax(weight_out->forward(weight_hidden->forward(outs[0])), 1);  // [B, L + 1, Z, X, Y]
  torch::Tensor sum;
  for (size_t i = 0; i < outs.size(); ++i) {
    torch::Tensor t = resize_like(outs[i], outs[0]) * w.narrow(1, int64_t(i), 1);
    sum = sum.defined() ? sum + t : t;
  }
  return pred_out->forward(pred_hidden->forward(sum));
}

}  // namespace hocc::baselines
