// Voxel mIoU: a confusion-matrix accumulator (Waymo-metrics style Update / Compute / Merge).
//
// Reproduces Occ3D-nuScenes' CVPR 2023 `Metric_mIoU` (spec metrics.md section 4) and SparseOcc's
// copy of it, generalised to any class set (free id and evaluated classes come from the config,
// nothing is hard-coded):
//   hist[g][p] counts masked voxels with ground truth g and prediction p (rows = GT, cols = pred).
//   The mask policy selects voxels: camera mask, LiDAR mask, none, or camera AND LiDAR.
//   GT values outside 0..num_ids-1 (255 = ignore) are dropped (the reference's `k` filter).
//   Predictions outside 0..num_ids-1 (e.g. 255) go to an extra column "invalid": an FN of the GT
//   class and an FP of no class. (The reference would put them in a wrong cell or fail.)
//   IoU[c] = hist[c][c] / (rowsum[c] + colsum[c] - hist[c][c]); free is a full member of the
//   matrix but enters the mean only if listed in `evaluated`.
//   NaN rules: kCvpr2023 -> NaN only when the denominator is 0 (class absent from GT and pred);
//              kSparseOcc -> NaN whenever rowsum[c] == 0 (class absent from GT).
//   mIoU = nanmean of IoU over `evaluated` (a fraction in 0..1; the reference prints x100).
// Geometric IoU: occupied (GT != free) vs free, derived exactly from the same counts
// (the "invalid" prediction column counts as occupied, like the ray caster treats 255).
// Counts are uint64, so accumulators of shards merge exactly.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hocc::metrics {

enum class MaskPolicy { kCamera, kLidar, kNone, kCameraAndLidar };
enum class NanRule { kCvpr2023, kSparseOcc };

std::string to_string(MaskPolicy m);
/// "camera" | "lidar" | "none" | "camera_and_lidar"; throws InputError (naming `where`) otherwise.
MaskPolicy mask_policy_from_string(const std::string& s, const std::string& where = "mask");
std::string to_string(NanRule r);
NanRule nan_rule_from_string(const std::string& s, const std::string& where = "nan_rule");

struct ConfusionResult {
  std::vector<double> iou;        ///< per class id (NaN per the rule)
  std::vector<double> precision;  ///< hist[c][c] / colsum[c] (NaN when 0/0)
  std::vector<double> recall;     ///< hist[c][c] / rowsum[c] (NaN when 0/0)
  double miou = 0;                ///< nanmean of iou over evaluated ids (NaN if all NaN), fraction
  double geometric_iou = 0;       ///< occupied-vs-free IoU (NaN when no occupied voxel in GT or pred)
  double free_iou = 0;            ///< IoU of free in the 2-class occupied/free matrix
};

class ConfusionAccumulator {
 public:
  ConfusionAccumulator() = default;
  /// `num_ids` label ids 0..num_ids-1 (<= 255), `free_id` < num_ids.
  ConfusionAccumulator(int num_ids, int free_id);

  /// Adds one frame of n voxels. `mask_camera` / `mask_lidar` (0/1 per voxel) may be null when
  /// the policy does not need them; a needed null mask is a std::invalid_argument.
  void update(const uint8_t* gt, const uint8_t* pred, const uint8_t* mask_camera, const uint8_t* mask_lidar, size_t n,
              MaskPolicy policy);
  /// Adds the counts of another accumulator (same num_ids / free_id, else std::invalid_argument).
  void merge(const ConfusionAccumulator& other);
  /// IoU etc. over `evaluated` ids with the given NaN rule.
  ConfusionResult compute(const std::vector<int>& evaluated, NanRule rule) const;

  int num_ids() const { return num_ids_; }
  int free_id() const { return free_id_; }
  /// hist[g][p], p == num_ids is the "invalid prediction" column.
  uint64_t count(int g, int p) const { return hist_[size_t(g) * cols() + p]; }
  uint64_t row_sum(int g) const;
  uint64_t col_sum(int p) const;
  uint64_t total() const;
  /// 2x2 [[occ-occ, occ-free], [free-occ, free-free]] (rows GT), as SparseOcc's 2-class mode.
  std::array<uint64_t, 4> geometric_hist() const;
  bool operator==(const ConfusionAccumulator& o) const {
    return num_ids_ == o.num_ids_ && free_id_ == o.free_id_ && hist_ == o.hist_;
  }

  /// {"num_ids", "free_id", "hist": [[...] x num_ids] with num_ids+1 columns}.
  nlohmann::json to_json() const;
  /// Inverse of to_json; throws InputError naming `where` on malformed input.
  static ConfusionAccumulator from_json(const nlohmann::json& j, const std::string& where);

 private:
  int num_ids_ = 0;
  int free_id_ = 0;
  std::vector<uint64_t> hist_;  // num_ids x (num_ids + 1)
  size_t cols() const { return size_t(num_ids_) + 1; }
};

/// nanmean as numpy computes it for these sizes (sum of non-NaN / count; NaN when none).
double nanmean(const std::vector<double>& v);

}  // namespace hocc::metrics
