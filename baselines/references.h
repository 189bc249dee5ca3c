// Non-learned reference predictors: the rows a learned model must beat for a table to mean
// anything. They implement OccupancyModel so that `hocc train` / `hocc predict` / `hocc run` use
// them like any model; "training" is one pass over the split that counts labels (no gradients).
//
//   model: prior         the majority label of each voxel position over the train split (no input)
//   model: lidar_sweep   the current sweep voxelised on the dataset grid, each hit voxel labelled
//                        with its z layer's majority occupied class over the train split; every
//                        other voxel free
//
// Both predict on the dataset grid (output_stride 1). Their `network:` section takes no keys.
// Counting uses the training targets as the runner makes them (labels outside train.label_mask
// are ignore and not counted). Logits are one-hot (1 for the predicted class, 0 elsewhere).
#pragma once

#include "models/model.h"

namespace hocc::baselines {

/// What both references share: not learned, the dataset grid as output, no images.
class ReferenceModel : public models::OccupancyModel {
 public:
  explicit ReferenceModel(const models::ModelContext& ctx) : ctx_(ctx) {}
  bool learned() const override { return false; }
  GridSpec output_grid() const override { return ctx_.grid; }
  int64_t output_stride() const override { return 1; }
  std::pair<int64_t, int64_t> image_size() const override { return {0, 0}; }
  std::vector<std::string> blocks() const override { return {}; }

 protected:
  models::ModelContext ctx_;
};

class PriorImpl : public ReferenceModel {
 public:
  explicit PriorImpl(const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  void observe(const models::FrameBatch& batch, const torch::Tensor& target) override;
  void finish_fit() override;
  std::string name() const override { return "prior"; }
  std::string modality() const override { return "none"; }

 private:
  torch::Tensor counts_;  ///< [K, X, Y, Z] int32 label counts while fitting (not saved)
  torch::Tensor labels_;  ///< [X, Y, Z] uint8 buffer: the majority label per voxel
};

class LidarSweepImpl : public ReferenceModel {
 public:
  explicit LidarSweepImpl(const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  void observe(const models::FrameBatch& batch, const torch::Tensor& target) override;
  void finish_fit() override;
  std::string name() const override { return "lidar_sweep"; }
  std::string modality() const override { return "lidar"; }

 private:
  torch::Tensor counts_;       ///< [Z, K] int64 occupied-label counts per z layer while fitting
  torch::Tensor layer_class_;  ///< [Z] int64 buffer: the majority occupied class of each z layer
};

/// Registers prior and lidar_sweep (called by register_baselines()).
void register_references();

}  // namespace hocc::baselines
