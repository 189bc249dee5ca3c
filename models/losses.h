// Occupancy losses (models.md section 12): sigmoid focal, Lovasz-softmax, MonoScene geo_scal and
// sem_scal. Inputs are flattened: logits / probabilities [V, K] over K classes and labels [V]
// int64; the caller removes nothing: voxels whose label is `ignore_id` are dropped here.
//
// Empty-class convention: hocc's class sets have free = 0 (Occ3D has free = the last id); the
// empty id is always a parameter (ClassSet::free_id), never assumed.
#pragma once

#include "models/common.h"

namespace hocc::models {

/// Sigmoid (one-vs-all) focal loss, mmdet / FB-OCC form: for each valid voxel i and class k with
/// t = onehot(y), p = sigmoid(z): FL = -alpha_t (1 - p_t)^gamma log(p_t) (computed as
/// BCEWithLogits * alpha_t * (1 - p_t)^gamma), times class_weights[k] when given; summed over k,
/// averaged over valid voxels. 0 when no voxel is valid.
torch::Tensor focal_loss(const torch::Tensor& logits, const torch::Tensor& labels, int64_t ignore_id,
                         double alpha = 0.25, double gamma = 2.0, const torch::Tensor& class_weights = {});

/// Lovasz-softmax (Berman et al.) on probabilities [V, K]: mean over the classes present among
/// the valid labels (classes = "present") of dot(sorted errors |fg_c - p_c| (desc), lovasz_grad);
/// the sort permutation is a constant. 0 when no class is present.
torch::Tensor lovasz_softmax(const torch::Tensor& probs, const torch::Tensor& labels, int64_t ignore_id);

/// MonoScene geo_scal on probabilities [V, K]: with p_ne = 1 - p[:, empty], t_ne = (y != empty)
/// over valid voxels, -log(precision) - log(recall) - log(specificity) where
/// precision = sum(t_ne p_ne) / sum(p_ne), recall = sum(t_ne p_ne) / sum(t_ne),
/// specificity = sum((1 - t_ne) p[:, empty]) / sum(1 - t_ne).
/// Each -log is clamped at 100 (F.binary_cross_entropy's log clamp); a term whose denominator is 0
/// (e.g. recall when no voxel is occupied) is left out rather than giving NaN.
torch::Tensor geo_scal_loss(const torch::Tensor& probs, const torch::Tensor& labels, int64_t empty_id,
                            int64_t ignore_id);

/// MonoScene sem_scal on probabilities [V, K]: for every class i in `classes` present among the
/// valid labels (t = (y == i)): -log(sum(p_i t) / sum(p_i)) if sum(p_i) > 0, -log(sum(p_i t) /
/// sum(t)), and -log(sum((1 - p_i)(1 - t)) / sum(1 - t)) if sum(1 - t) > 0; the sum over those
/// classes divided by their count. MonoScene passes all K classes (empty included); FB-OCC /
/// FlashOcc pass the non-empty ones only. Same log clamp as geo_scal. 0 when none is present.
torch::Tensor sem_scal_loss(const torch::Tensor& probs, const torch::Tensor& labels,
                            const std::vector<int64_t>& classes, int64_t ignore_id);

struct LossConfig {
  double focal = 1.0, lovasz = 1.0, sem_scal = 1.0, geo_scal = 1.0;  ///< term weights
  double focal_alpha = 0.25, focal_gamma = 2.0;
  bool sem_scal_include_empty = false;  ///< true: MonoScene (all classes); false: FB-OCC (non-empty only)
  /// Keys: focal, lovasz, sem_scal, geo_scal (weights >= 0), focal_alpha, focal_gamma,
  /// sem_scal_include_empty.
  static LossConfig from_config(const ConfigNode& node);
};

struct LossTerms {
  torch::Tensor total, focal, lovasz, sem_scal, geo_scal;  ///< scalars; total = weighted sum
};

/// The HumanoidOcc loss on a model output: logits [B, K, X, Y, Z], labels [B, X, Y, Z] (uint8 or
/// int64 class ids, `ignore_id` = not scored); `empty_id` is the class set's free id.
LossTerms occupancy_loss(const torch::Tensor& logits, const torch::Tensor& labels, const LossConfig& cfg,
                         int64_t empty_id, int64_t ignore_id);

}  // namespace hocc::models
