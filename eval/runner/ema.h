#pragma once
// Exponential moving average of a model's weights (train.ema_decay; docs/TRAINING.md): the
// weights that hocc train writes to model.pt and scores in its in-training evaluations when on.
// Short CPU schedules end wherever the last few hundred steps of a swinging curve happen to be
// (results/runner/learning.md); the average over the last ~1 / (1 - decay) steps does not. The
// mmdet3d configs of BEVDet and FB-Occ train with the same kind of hook (MEGVIIEMAHook).

#include <torch/torch.h>

#include <vector>

namespace hocc::runner {

class WeightAverage {
 public:
  /// Tracks every parameter and floating-point buffer of `model` (BatchNorm running statistics
  /// too; integer buffers are copied). `decay` in (0, 1).
  WeightAverage(torch::nn::Module& model, double decay);
  /// After optimizer step number `updates` (1-based): avg = d avg + (1 - d) w with
  /// d = min(decay, (1 + updates) / (10 + updates)), the warm-up that keeps the first steps'
  /// random weights from dominating.
  void update(int64_t updates);
  /// Exchanges the model's values with the averages (call twice to restore).
  void swap();
  void save(torch::serialize::OutputArchive& a) const;
  void load(torch::serialize::InputArchive& a);

 private:
  std::vector<torch::Tensor> live_;  ///< the model's tensors (parameters, then buffers)
  std::vector<torch::Tensor> avg_;   ///< their averages
  double decay_;
};

}  // namespace hocc::runner
