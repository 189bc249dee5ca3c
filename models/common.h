// Shared pieces of the hocc networks: conv + norm + activation units, a multiply-accumulate
// counter for `hocc model-info`, config helpers and the torch runtime hook.
//
// Tensor conventions of models/ (see docs/MODELS.md):
//   images   [B, N, 3, H, W]  float, normalised per channel, N cameras
//   BEV      [B, C, X, Y]     row index = ego x cell, column = ego y cell (the dataset grid's
//                             x-major order, core/grid.h), cell (i, j) centred at
//                             (min.x + (i + 0.5) v, min.y + (j + 0.5) v)
//   volumes  [B, C, Z, X, Y]  inside the head; model outputs are [B, K, X, Y, Z]
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace hocc {
class ConfigNode;
}

namespace hocc::models {

/// Sets torch's intra-op thread count to the number of hardware threads (libtorch defaults to 1
/// on the 2-core machines hocc targets), or to $HOCC_THREADS when set, and pins OpenBLAS to one
/// thread so that training is bit-reproducible (docs/TRAINING.md). Also installed as core's runtime hook by a static
/// initialiser of this library, so init_runtime() calls it.
void install_runtime();

// ------------------------------------------------------------------ MAC counting
/// Counts multiply-accumulates of Conv/Linear layers per named block during one forward pass
/// (norms, activations and grid_sample are not counted; they add < 1 %). Not thread-safe: used
/// by model-info, off by default (then counting costs one branch per layer).
class MacCounter {
 public:
  static MacCounter& get();
  void start() {
    enabled_ = true;
    macs_.clear();
    order_.clear();
  }
  void stop() { enabled_ = false; }
  bool enabled() const { return enabled_; }
  void add(int64_t macs);
  /// Block that add() charges; set through MacScope.
  std::string current = "other";
  const std::map<std::string, int64_t>& macs() const { return macs_; }
  const std::vector<std::string>& order() const { return order_; }

 private:
  bool enabled_ = false;
  std::map<std::string, int64_t> macs_;
  std::vector<std::string> order_;
};

/// RAII: charges MACs counted in its lifetime to `block`.
class MacScope {
 public:
  explicit MacScope(const std::string& block);
  ~MacScope();
  MacScope(const MacScope&) = delete;
  MacScope& operator=(const MacScope&) = delete;

 private:
  std::string saved_;
};

/// Forward of a Conv2d / ConvTranspose2d / Linear that also counts its MACs.
torch::Tensor counted(torch::nn::Conv2d& m, const torch::Tensor& x);
torch::Tensor counted(torch::nn::ConvTranspose2d& m, const torch::Tensor& x);
torch::Tensor counted(torch::nn::Linear& m, const torch::Tensor& x);

// ------------------------------------------------------------------ conv units
/// Conv2d (k x k, stride, padding k/2, no bias) + BatchNorm2d + optional ReLU: the unit of every
/// CNN here. BN eps/momentum default to torchvision's; PointPillars uses 1e-3 / 0.01.
struct ConvBNActImpl : torch::nn::Module {
  ConvBNActImpl(int64_t in, int64_t out, int64_t k = 3, int64_t stride = 1, bool relu = true, double bn_eps = 1e-5,
                double bn_momentum = 0.1);
  /// x: [B, in, H, W] -> [B, out, ceil(H / stride), ceil(W / stride)]
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
  bool relu;
};
TORCH_MODULE(ConvBNAct);

/// Number of trainable parameters of a module (sum of numel).
int64_t count_parameters(const torch::nn::Module& m);

// ------------------------------------------------------------------ config helpers
std::vector<int64_t> get_int_list(const ConfigNode& node, const std::string& key);
std::vector<double> get_double_list(const ConfigNode& node, const std::string& key);
/// Throws InputError at `key` unless lo <= v <= hi.
int64_t get_int_in(const ConfigNode& node, const std::string& key, int64_t fallback, int64_t lo, int64_t hi);
/// Throws InputError at `key` unless the value is one of `allowed`.
std::string get_choice(const ConfigNode& node, const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& allowed);

}  // namespace hocc::models
