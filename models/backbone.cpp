#include "models/backbone.h"

#include "core/config.h"

namespace hocc::models {

namespace {

namespace nn = torch::nn;

nn::Conv2d conv(int64_t in, int64_t out, int64_t k, int64_t stride, bool bias = false) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2).bias(bias));
}

// torchvision BasicBlock / Bottleneck (stride on the 3x3 conv, "ResNet v1.5"), 1x1 + BN projection
// shortcut when the shape changes.
struct BlockImpl : nn::Module {
  BlockImpl(bool bottleneck, int64_t in, int64_t width, int64_t stride) : bottleneck(bottleneck) {
    int64_t out = bottleneck ? width * 4 : width;
    if (bottleneck) {
      c1 = register_module("c1", ConvBNAct(in, width, 1, 1));
      c2 = register_module("c2", ConvBNAct(width, width, 3, stride));
      c3 = register_module("c3", ConvBNAct(width, out, 1, 1, false));
    } else {
      c1 = register_module("c1", ConvBNAct(in, width, 3, stride));
      c2 = register_module("c2", ConvBNAct(width, out, 3, 1, false));
    }
    if (stride != 1 || in != out) down = register_module("down", ConvBNAct(in, out, 1, stride, false));
    // Zero-init the last BN gamma: each block starts as identity (torchvision zero_init_residual),
    // which keeps the randomly initialised deep trunk stable without pre-trained weights.
    auto& last = bottleneck ? c3 : c2;
    torch::nn::init::zeros_(last->bn->weight);
  }
  torch::Tensor forward(const torch::Tensor& x) {
    torch::Tensor y = c2->forward(c1->forward(x));
    if (bottleneck) y = c3->forward(y);
    torch::Tensor s = down ? down->forward(x) : x;
    return torch::relu(y + s);
  }
  bool bottleneck;
  ConvBNAct c1{nullptr}, c2{nullptr}, c3{nullptr}, down{nullptr};
};
TORCH_MODULE(Block);

}  // namespace

ResNetConfig ResNetConfig::from_config(const ConfigNode& node) {
  ResNetConfig c;
  if (node.has("depth")) {
    int64_t d = node.get<int64_t>("depth");
    if (d == 18) c.layers = {2, 2, 2, 2}, c.block = "basic";
    else if (d == 34) c.layers = {3, 4, 6, 3}, c.block = "basic";
    else if (d == 50) c.layers = {3, 4, 6, 3}, c.block = "bottleneck";
    else node.fail_key("depth", "expected 18, 34 or 50 (or give block and layers instead), got " + std::to_string(d));
  }
  c.block = get_choice(node, "block", c.block, {"basic", "bottleneck"});
  if (node.has("layers")) c.layers = get_int_list(node, "layers");
  if (node.has("widths")) c.widths = get_int_list(node, "widths");
  c.stem_channels = get_int_in(node, "stem_channels", c.stem_channels, 1, 4096);
  c.stem_kernel = node.get<int64_t>("stem_kernel", c.stem_kernel);
  if (c.stem_kernel != 3 && c.stem_kernel != 7) node.fail_key("stem_kernel", "expected 3 or 7");
  if (node.has("out_stages")) c.out_stages = get_int_list(node, "out_stages");
  if (c.layers.size() != 4 || c.widths.size() != 4) node.fail("layers and widths need 4 entries (one per stage)");
  for (auto v : c.layers)
    if (v < 1) node.fail_key("layers", "every stage needs at least one block");
  for (auto v : c.widths)
    if (v < 1) node.fail_key("widths", "widths must be positive");
  if (c.out_stages.empty()) node.fail_key("out_stages", "at least one stage must be returned");
  for (size_t i = 0; i < c.out_stages.size(); ++i)
    if (c.out_stages[i] < 0 || c.out_stages[i] > 3 || (i > 0 && c.out_stages[i] <= c.out_stages[i - 1]))
      node.fail_key("out_stages", "expected increasing stage indices in 0..3");
  node.finish();
  return c;
}

ResNetImpl::ResNetImpl(const ResNetConfig& c) : cfg(c) {
  stem = register_module("stem", ConvBNAct(3, cfg.stem_channels, cfg.stem_kernel, 2));
  int64_t in = cfg.stem_channels;
  // Only build the stages up to the last one returned (the rest would be dead parameters).
  for (int64_t s = 0; s <= cfg.out_stages.back(); ++s) {
    nn::Sequential seq;
    for (int64_t b = 0; b < cfg.layers[s]; ++b) {
      seq->push_back(Block(cfg.block == "bottleneck", in, cfg.widths[s], (b == 0 && s > 0) ? 2 : 1));
      in = cfg.stage_channels(s);
    }
    stages.push_back(register_module("layer" + std::to_string(s + 1), seq));
  }
  for (auto& m : modules(false))
    if (auto* cv = m->as<nn::Conv2d>()) nn::init::kaiming_normal_(cv->weight, 0, torch::kFanOut, torch::kReLU);
}

std::vector<torch::Tensor> ResNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = stem->forward(x);
  y = torch::max_pool2d(y, 3, 2, 1);
  std::vector<torch::Tensor> out;
  size_t next = 0;
  for (size_t s = 0; s < stages.size(); ++s) {
    y = stages[s]->forward(y);
    if (next < cfg.out_stages.size() && cfg.out_stages[next] == int64_t(s)) {
      out.push_back(y);
      ++next;
    }
  }
  return out;
}

FPNConfig FPNConfig::from_config(const ConfigNode& node) {
  FPNConfig c;
  c.out_channels = get_int_in(node, "out_channels", c.out_channels, 1, 4096);
  c.num_outs = get_int_in(node, "num_outs", c.num_outs, 1, 8);
  node.finish();
  return c;
}

FPNImpl::FPNImpl(const std::vector<int64_t>& in_channels, const FPNConfig& c) : cfg(c) {
  if (cfg.num_outs > int64_t(in_channels.size()))
    throw InputError("fpn.num_outs (" + std::to_string(cfg.num_outs) + ") exceeds the number of backbone outputs (" +
                     std::to_string(in_channels.size()) + ")");
  for (size_t l = 0; l < in_channels.size(); ++l)
    lateral.push_back(
        register_module("lateral" + std::to_string(l), conv(in_channels[l], cfg.out_channels, 1, 1, true)));
  for (int64_t l = 0; l < cfg.num_outs; ++l)
    output.push_back(
        register_module("output" + std::to_string(l), conv(cfg.out_channels, cfg.out_channels, 3, 1, true)));
  for (auto& m : modules(false))
    if (auto* cv = m->as<nn::Conv2d>()) {
      nn::init::xavier_uniform_(cv->weight);
      nn::init::zeros_(cv->bias);
    }
}

std::vector<torch::Tensor> FPNImpl::forward(const std::vector<torch::Tensor>& feats) {
  std::vector<torch::Tensor> lat(feats.size());
  for (size_t l = 0; l < feats.size(); ++l) lat[l] = counted(lateral[l], feats[l]);
  for (size_t l = feats.size() - 1; l > 0; --l) {
    auto up = torch::nn::functional::interpolate(lat[l],
                                                 torch::nn::functional::InterpolateFuncOptions()
                                                     .size(std::vector<int64_t>{lat[l - 1].size(2), lat[l - 1].size(3)})
                                                     .mode(torch::kNearest));
    lat[l - 1] = lat[l - 1] + up;
  }
  std::vector<torch::Tensor> out;
  for (int64_t l = 0; l < cfg.num_outs; ++l) out.push_back(counted(output[l], lat[l]));
  return out;
}

}  // namespace hocc::models
