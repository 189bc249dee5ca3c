#include "baselines/references.h"

#include "core/config.h"
#include "models/pointpillars.h"

namespace hocc::baselines {

namespace {

// Labels [B, X, Y, Z] int64 -> one-hot logits [B, K, X, Y, Z] float.
torch::Tensor one_hot_logits(const torch::Tensor& labels, int64_t K) {
  return torch::one_hot(labels.to(torch::kLong), K).permute({0, 4, 1, 2, 3}).to(torch::kFloat).contiguous();
}

}  // namespace

PriorImpl::PriorImpl(const models::ModelContext& ctx) : ReferenceModel(ctx) {
  const auto& d = ctx.grid.dims;
  labels_ = register_buffer("labels", torch::full({d.x(), d.y(), d.z()}, ctx.free_id, torch::kUInt8));
}

void PriorImpl::observe(const models::FrameBatch&, const torch::Tensor& target) {
  const int64_t K = ctx_.num_classes;
  if (!counts_.defined()) counts_ = torch::zeros({K, labels_.size(0), labels_.size(1), labels_.size(2)}, torch::kInt);
  for (int64_t b = 0; b < target.size(0); ++b) {
    torch::Tensor y = target[b].to(torch::kLong);
    torch::Tensor valid = y != ctx_.ignore_id;
    // counts[y, voxel] += 1 for the valid voxels: one flat index_add.
    torch::Tensor flat =
        (y.clamp(0, K - 1) * y.numel() + torch::arange(y.numel()).view(y.sizes())).masked_select(valid);
    counts_.view({-1}).index_add_(0, flat, torch::ones({flat.numel()}, torch::kInt));
  }
}

void PriorImpl::finish_fit() {
  if (!counts_.defined()) return;
  // argmax takes the first maximum: ties go to the lower id, so never-seen voxels are free (id 0)
  // when free is 0; otherwise set them to free explicitly.
  torch::Tensor best = counts_.argmax(0);
  best.masked_fill_(counts_.sum(0) == 0, ctx_.free_id);
  labels_.copy_(best.to(torch::kUInt8));
  counts_ = torch::Tensor();
}

models::ModelOutput PriorImpl::forward(const models::FrameBatch& in) {
  const int64_t B = in.batch_size();
  return {one_hot_logits(labels_.unsqueeze(0).expand({B, -1, -1, -1}), ctx_.num_classes), {}};
}

LidarSweepImpl::LidarSweepImpl(const models::ModelContext& ctx) : ReferenceModel(ctx) {
  layer_class_ = register_buffer("layer_class", torch::full({ctx.grid.dims.z()}, ctx.free_id, torch::kLong));
}

void LidarSweepImpl::observe(const models::FrameBatch&, const torch::Tensor& target) {
  const int64_t K = ctx_.num_classes, Z = layer_class_.size(0);
  if (!counts_.defined()) counts_ = torch::zeros({Z, K}, torch::kLong);
  torch::Tensor y = target.to(torch::kLong);
  torch::Tensor occupied = (y != ctx_.ignore_id) & (y != ctx_.free_id);
  torch::Tensor z = torch::arange(Z).view({1, 1, 1, Z}).expand(y.sizes());
  torch::Tensor flat = (z * K + y.clamp(0, K - 1)).masked_select(occupied);
  counts_.view({-1}).index_add_(0, flat, torch::ones({flat.numel()}, torch::kLong));
}

void LidarSweepImpl::finish_fit() {
  if (!counts_.defined()) return;
  torch::Tensor best = counts_.argmax(1);
  best.masked_fill_(counts_.sum(1) == 0, ctx_.free_id);
  layer_class_.copy_(best);
  counts_ = torch::Tensor();
}

models::ModelOutput LidarSweepImpl::forward(const models::FrameBatch& in) {
  torch::Tensor hit = models::lidar_occupancy(in.points, ctx_.grid).squeeze(1) > 0.5;  // [B, Z, X, Y]
  torch::Tensor cls = layer_class_.view({1, -1, 1, 1}).expand(hit.sizes());
  torch::Tensor labels = torch::where(hit, cls, torch::full({}, ctx_.free_id, torch::kLong));
  return {one_hot_logits(labels.permute({0, 2, 3, 1}), ctx_.num_classes), {}};
}

void register_references() {
  models::register_model(
      {"prior", "Prior (voxel majority)", "none",
       [](const ConfigNode& cfg, const models::ModelContext& ctx) -> std::shared_ptr<models::OccupancyModel> {
         (void)cfg;  // no keys: create_model finishes the section
         return std::make_shared<PriorImpl>(ctx);
       }});
  models::register_model(
      {"lidar_sweep", "LiDAR sweep (layer majority)", "lidar",
       [](const ConfigNode& cfg, const models::ModelContext& ctx) -> std::shared_ptr<models::OccupancyModel> {
         (void)cfg;
         return std::make_shared<LidarSweepImpl>(ctx);
       }});
}

}  // namespace hocc::baselines
