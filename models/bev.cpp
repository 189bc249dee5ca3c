#include "models/bev.h"

#include <algorithm>

#include "core/config.h"

namespace hocc::models {

namespace F = torch::nn::functional;
namespace nn = torch::nn;

namespace {

// BEVDet CustomResNet BasicBlock: the downsampling shortcut is a strided 3x3 conv with bias, no BN.
struct BevBlockImpl : nn::Module {
  BevBlockImpl(int64_t in, int64_t out, int64_t stride) {
    c1 = register_module("c1", ConvBNAct(in, out, 3, stride));
    c2 = register_module("c2", ConvBNAct(out, out, 3, 1, false));
    if (stride != 1 || in != out)
      down = register_module("down", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(true)));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor s = down ? counted(down, x) : x;
    return torch::relu(c2->forward(c1->forward(x)) + s);
  }
  ConvBNAct c1{nullptr}, c2{nullptr};
  nn::Conv2d down{nullptr};
};
TORCH_MODULE(BevBlock);

// Bilinear (align_corners) upsampling to the size of `like`: BEVDet's x4 / x2 scale factors, but
// exact when a stride-2 stage rounded an odd size up (100 -> 50 -> 25 -> 13).
torch::Tensor upsample(const torch::Tensor& x, const torch::Tensor& like) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{like.size(2), like.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(true));
}

// The z taps of a stride-1 Conv3dZFold summed with shifted adds: out[:, z] = sum_t y[:, z + t - p, t]
// for y [B, Z, kz, C, X, Y]. The same sums in the same order as slicing a zero-padded copy (so
// the same bytes), but the backward writes each gradient element once: through autograd's
// slice and select backwards it zero-filled and added the whole padded [B, Z + 2p, kz, C, X, Y]
// volume once per tap, the largest cost of a quick training step (torch profile, docs/TRAINING.md).
struct ZTapSum : torch::autograd::Function<ZTapSum> {
  static std::pair<int64_t, int64_t> rows(int64_t Z, int64_t d) {  // output rows z with 0 <= z + d < Z
    return {std::max<int64_t>(0, -d), std::min<int64_t>(Z, Z - d)};
  }
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& y, int64_t p) {
    const int64_t Z = y.size(1), kz = y.size(2);
    ctx->saved_data["p"] = p;
    ctx->saved_data["kz"] = kz;
    torch::Tensor out = torch::zeros({y.size(0), Z, y.size(3), y.size(4), y.size(5)}, y.options());
    for (int64_t t = 0; t < kz; ++t) {
      const auto [lo, hi] = rows(Z, t - p);
      if (lo < hi) out.slice(1, lo, hi).add_(y.select(2, t).slice(1, lo + t - p, hi + t - p));
    }
    return out;
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const int64_t p = ctx->saved_data["p"].toInt(), kz = ctx->saved_data["kz"].toInt();
    const torch::Tensor& g = grads[0];  // [B, Z, C, X, Y]
    const int64_t Z = g.size(1);
    torch::Tensor gy = torch::empty({g.size(0), Z, kz, g.size(2), g.size(3), g.size(4)}, g.options());
    for (int64_t t = 0; t < kz; ++t) {
      const int64_t d = t - p;
      const auto [lo, hi] = rows(Z, d);
      torch::Tensor gt = gy.select(2, t);
      if (lo < hi) gt.slice(1, lo + d, hi + d).copy_(g.slice(1, lo, hi));
      // Input rows that reach no output row through this tap.
      if (lo + d > 0) gt.slice(1, 0, std::min(Z, lo + d)).zero_();
      if (hi + d < Z) gt.slice(1, std::max<int64_t>(0, hi + d), Z).zero_();
    }
    return {gy, torch::Tensor()};
  }
};

}  // namespace

BevEncoderConfig BevEncoderConfig::from_config(const ConfigNode& node) {
  BevEncoderConfig c;
  if (node.has("channels")) c.channels = get_int_list(node, "channels");
  if (node.has("blocks")) c.blocks = get_int_list(node, "blocks");
  if (c.channels.size() != 3 || c.blocks.size() != 3)
    node.fail("channels and blocks need 3 entries (FPN_LSS uses stages 0 and 2)");
  for (auto b : c.blocks)
    if (b < 1) node.fail_key("blocks", "every stage needs at least one block");
  c.neck_mid = get_int_in(node, "neck_mid", c.neck_mid, 1, 4096);
  c.out_channels = get_int_in(node, "out_channels", c.out_channels, 1, 4096);
  node.finish();
  return c;
}

BevEncoderImpl::BevEncoderImpl(int64_t in, const BevEncoderConfig& c) : cfg(c) {
  for (size_t s = 0; s < 3; ++s) {
    nn::Sequential seq;
    seq->push_back(BevBlock(in, cfg.channels[s], 2));
    for (int64_t b = 1; b < cfg.blocks[s]; ++b) seq->push_back(BevBlock(cfg.channels[s], cfg.channels[s], 1));
    stages.push_back(register_module("stage" + std::to_string(s), seq));
    in = cfg.channels[s];
  }
  n1 = register_module("neck1", ConvBNAct(cfg.channels[0] + cfg.channels[2], cfg.neck_mid, 3));
  n2 = register_module("neck2", ConvBNAct(cfg.neck_mid, cfg.neck_mid, 3));
  n3 = register_module("neck3", ConvBNAct(cfg.neck_mid, cfg.out_channels, 3));
  n4 = register_module("neck4", nn::Conv2d(nn::Conv2dOptions(cfg.out_channels, cfg.out_channels, 1)));
}

torch::Tensor BevEncoderImpl::forward(const torch::Tensor& x) {
  torch::Tensor f0 = stages[0]->forward(x);
  torch::Tensor f1 = stages[1]->forward(f0);
  torch::Tensor f2 = stages[2]->forward(f1);
  torch::Tensor y = torch::cat({f0, upsample(f2, f0)}, 1);
  y = n2->forward(n1->forward(y));
  y = n3->forward(upsample(y, x));
  return counted(n4, y);
}

Conv3dZFoldImpl::Conv3dZFoldImpl(int64_t in_, int64_t out_, int64_t kz_, int64_t k_, int64_t stride_, bool with_bias)
    : in(in_), out(out_), kz(kz_), k(k_), stride(stride_) {
  // Same default init as torch::nn::Conv3d (kaiming_uniform with a = sqrt(5), fan_in bias bound).
  weight = register_parameter("weight", torch::empty({out, in, kz, k, k}));
  nn::init::kaiming_uniform_(weight, std::sqrt(5.0));
  if (with_bias) {
    const double bound = 1.0 / std::sqrt(double(in * kz * k * k));
    bias = register_parameter("bias", torch::empty({out}).uniform_(-bound, bound));
  }
}

torch::Tensor Conv3dZFoldImpl::forward(const torch::Tensor& x) {
  const int64_t B = x.size(0), C = x.size(1), Z = x.size(2), X = x.size(3), Y = x.size(4);
  const int64_t p = kz / 2;
  const int64_t Zo = (Z + 2 * p - kz) / stride + 1;
  torch::Tensor xf = x.permute({0, 2, 1, 3, 4}).reshape({B * Z, C, X, Y});
  torch::Tensor w2 = weight.permute({2, 0, 1, 3, 4}).reshape({kz * out, in, k, k});
  torch::Tensor y = F::conv2d(xf, w2, F::Conv2dFuncOptions().stride(stride).padding(k / 2));
  const int64_t Xo = y.size(2), Yo = y.size(3);
  y = y.view({B, Z, kz, out, Xo, Yo});
  torch::Tensor res;
  if (kz == 1 && stride == 1) {
    res = y.select(2, 0);
  } else if (stride == 1 && kz % 2 == 1) {
    res = ZTapSum::apply(y, p);
  } else {
    torch::Tensor yp = p > 0 ? torch::cat({torch::zeros({B, p, kz, out, Xo, Yo}, y.options()), y,
                                           torch::zeros({B, p, kz, out, Xo, Yo}, y.options())},
                                          1)
                             : y;
    for (int64_t t = 0; t < kz; ++t) {
      torch::Tensor term = yp.slice(1, t, t + stride * (Zo - 1) + 1, stride).select(2, t);  // [B, Zo, out, Xo, Yo]
      res = res.defined() ? res + term : term;
    }
  }
  res = res.permute({0, 2, 1, 3, 4});
  if (bias.defined()) res = res + bias.view({1, out, 1, 1, 1});
  auto& mc = MacCounter::get();
  if (mc.enabled()) mc.add(res.numel() * in * kz * k * k);  // the Conv3d it replaces
  return res;
}

OccHeadConfig OccHeadConfig::from_config(const ConfigNode& node) {
  OccHeadConfig c;
  c.height_channels = get_int_in(node, "height_channels", c.height_channels, 1, 1024);
  c.z_bins = get_int_in(node, "z_bins", c.z_bins, 1, 256);
  c.blocks3d = get_int_in(node, "blocks3d", c.blocks3d, 0, 8);
  c.c2h_kernel = get_int_in(node, "c2h_kernel", c.c2h_kernel, 1, 3);
  if (c.c2h_kernel == 2) node.fail_key("c2h_kernel", "expected 1 or 3");
  node.finish();
  return c;
}

ChannelToHeightHeadImpl::ChannelToHeightHeadImpl(int64_t in, int64_t K, const OccHeadConfig& c) : cfg(c) {
  const int64_t Ch = cfg.height_channels;
  const int64_t k = cfg.c2h_kernel;
  c2h = register_module("c2h", nn::Conv2d(nn::Conv2dOptions(in, Ch * cfg.z_bins, k).padding(k / 2)));
  int64_t c_in = Ch + cfg.extra_channels;
  for (int64_t i = 0; i < cfg.blocks3d; ++i) {
    convs.push_back(register_module("conv3d" + std::to_string(i), Conv3dZFold(c_in, Ch, 3, 3, 1, false)));
    bns.push_back(register_module("bn3d" + std::to_string(i), nn::BatchNorm3d(Ch)));
    c_in = Ch;
  }
  cls = register_module("cls", Conv3dZFold(c_in, K, 1, 1, 1, true));
  if (cfg.extra_channels > 0) {
    extra_cls = register_module("extra_cls", Conv3dZFold(cfg.extra_channels, K, 1, 1, 1, false));
    torch::NoGradGuard ng;
    extra_cls->weight.zero_();
  }
}

torch::Tensor ChannelToHeightHeadImpl::forward(const torch::Tensor& x, const torch::Tensor& extra) {
  // Channel-to-height on features (not logits): channel index = c * Z + z. On the BEV grid, then
  // the volume's features upsampled bilinearly in x, y (the conv at the BEV resolution costs a
  // quarter of the same conv after upsampling).
  torch::Tensor y = counted(c2h, x);
  if (cfg.upsample > 1)
    y = F::interpolate(y, F::InterpolateFuncOptions()
                              .size(std::vector<int64_t>{y.size(2) * cfg.upsample, y.size(3) * cfg.upsample})
                              .mode(torch::kBilinear)
                              .align_corners(false));
  const int64_t B = y.size(0), X = y.size(2), Y = y.size(3);
  torch::Tensor v = y.view({B, cfg.height_channels, cfg.z_bins, X, Y});
  TORCH_CHECK(cfg.extra_channels == 0 || (extra.defined() && extra.size(1) == cfg.extra_channels),
              "ChannelToHeightHead: expected ", cfg.extra_channels, " extra channels");
  if (cfg.extra_channels > 0) v = torch::cat({v, extra.to(v.scalar_type())}, 1);
  for (size_t i = 0; i < convs.size(); ++i) v = torch::relu(bns[i]->forward(convs[i]->forward(v)));
  torch::Tensor logits = cls->forward(v);
  if (extra_cls) logits = logits + extra_cls->forward(extra.to(logits.scalar_type()));
  return logits.permute({0, 1, 3, 4, 2});  // [B, K, Z, X, Y] -> [B, K, X, Y, Z]
}

}  // namespace hocc::models
