// RayIoU, RayPQ and the CVPR 2024 flow metrics (AVE, OccScore) from cast rays (spec metrics.md
// sections 2.4, 2.5 and 3). Every accumulator holds counts (and exact fixed-point sums), so
// shards of an evaluation merge exactly: merge(a, b) gives the same bytes as one run over a+b.
//
// Rows: the ground-truth and predicted RayHit of the same (origin, ray), see ray_cast.h.
// Kept rows: GT label != free id (this also drops GT rays that leave the grid without a hit).
// Per class c (all ids 0..num_ids-1; labels >= num_ids such as 255 count for no class):
//   gt_cnt[c]  += #(G.label == c)          pred_cnt[c] += #(P.label == c)
//   tp[t][c]   += #(G.label == c and P.label == c and |P.depth - G.depth| < t)   (float32, strict)
//   IoU[t][c] = tp / (gt_cnt + pred_cnt - tp), NaN when 0/0.
//   RayIoU@t = nanmean over the evaluated ids; RayIoU = nanmean over all thresholds x evaluated.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "metrics/ray_cast.h"

namespace hocc::metrics {

/// An exact, associative sum of non-negative reals: each term is rounded once to a multiple of
/// 2^-64 and added as a 128-bit integer (|sum| < 2^63). Used for the RayPQ IoU sums and the AVE
/// flow-error sums so that merging shards in any order gives identical bits. The rounding
/// (<= 2^-65 per term) is far below the 1e-9 agreement required with the reference.
class FixedSum {
 public:
  void add(double x);
  void merge(const FixedSum& o) { v_ += o.v_; }
  double value() const;
  bool operator==(const FixedSum& o) const { return v_ == o.v_; }
  /// Decimal string of the 128-bit integer (units of 2^-64), for JSON.
  std::string to_string() const;
  static FixedSum from_string(const std::string& s, const std::string& where);

 private:
  __int128 v_ = 0;
};

struct RayIoUResult {
  std::vector<double> thresholds;
  std::vector<std::vector<double>> iou;  ///< [threshold][class id], NaN per the rule above
  std::vector<double> ray_iou_at;        ///< RayIoU@t per threshold
  double ray_iou = 0;                    ///< mean over thresholds x evaluated classes
};

class RayTally {
 public:
  RayTally() = default;
  RayTally(int num_ids, int free_id, std::vector<double> thresholds);

  /// Adds n rows. `keep` (optional, 0/1 per row) further restricts the rows (distance bands).
  /// `float16_depths`: round both depths to IEEE half first (the challenge server's submission
  /// format, section 2.5).
  void update(const RayHit* gt, const RayHit* pred, size_t n, const uint8_t* keep = nullptr,
              bool float16_depths = false);
  void merge(const RayTally& o);
  RayIoUResult compute(const std::vector<int>& evaluated) const;

  int num_ids() const { return num_ids_; }
  int free_id() const { return free_id_; }
  const std::vector<double>& thresholds() const { return thresholds_; }
  uint64_t gt_cnt(int c) const { return gt_cnt_[c]; }
  uint64_t pred_cnt(int c) const { return pred_cnt_[c]; }
  uint64_t tp(size_t t, int c) const { return tp_[t * num_ids_ + c]; }
  uint64_t rows() const { return rows_; }
  bool operator==(const RayTally& o) const {
    return num_ids_ == o.num_ids_ && free_id_ == o.free_id_ && thresholds_ == o.thresholds_ && gt_cnt_ == o.gt_cnt_ &&
           pred_cnt_ == o.pred_cnt_ && tp_ == o.tp_ && rows_ == o.rows_;
  }
  nlohmann::json to_json() const;
  static RayTally from_json(const nlohmann::json& j, const std::string& where);

 private:
  int num_ids_ = 0, free_id_ = 0;
  std::vector<double> thresholds_;
  std::vector<float> thr_f_;  // thresholds as float32 (numpy compares the float32 error with them)
  std::vector<uint64_t> gt_cnt_, pred_cnt_, tp_;
  uint64_t rows_ = 0;  // kept rows
};

/// RayPQ (SparseOcc ray_pq.py). Instances are read at the hit voxels.
struct RayPQResult {
  std::vector<std::vector<double>> pq, sq, rq;  ///< [threshold][class id]
  std::vector<double> ray_pq_at;
  double ray_pq = 0;
};

class RayPQTally {
 public:
  RayPQTally() = default;
  /// `thing_ids`: classes whose GT instances are separate segments (SparseOcc: car, truck,
  /// construction_vehicle, bus, trailer, motorcycle, bicycle, pedestrian by name); other non-free
  /// classes are one segment per sample. min_points: segments smaller than this are not FN / FP.
  RayPQTally(int num_ids, int free_id, std::vector<double> thresholds, std::vector<int> thing_ids, int min_points = 10);
  /// One sample's rows (all rows; the kept-row filter is applied here). inst_gt / inst_pred are
  /// the instance grids (x-major, int32) read at each row's hit voxel.
  void update(const RayHit* gt, const RayHit* pred, size_t n, const int32_t* inst_gt, const int32_t* inst_pred);
  void merge(const RayPQTally& o);
  RayPQResult compute(const std::vector<int>& evaluated) const;
  bool operator==(const RayPQTally& o) const;
  nlohmann::json to_json() const;
  static RayPQTally from_json(const nlohmann::json& j, const std::string& where);

 private:
  int num_ids_ = 0, free_id_ = 0, min_points_ = 10;
  std::vector<double> thresholds_;
  std::vector<int> thing_ids_;
  std::vector<uint64_t> tp_, fp_, fn_;
  std::vector<FixedSum> iou_sum_;
};

/// AVE of the CVPR 2024 Occupancy & Flow challenge (section 2.5).
struct FlowResult {
  std::vector<double> ave;  ///< per class id at the AVE threshold (NaN for non-flow classes, 0/0)
  double mave = 0;          ///< nanmean over the evaluated flow classes
};

class FlowTally {
 public:
  FlowTally() = default;
  /// `ave_threshold_index`: which threshold the AVE is read at (2 m = index 1 in the challenge).
  /// `server_variant`: tools/ray_iou/metric.py: float16 rows and its bug (a flow class with >= 1 TP
  /// in a sample adds the flow error of ALL kept rows of the sample).
  FlowTally(int num_ids, int free_id, std::vector<double> thresholds, std::vector<int> flow_ids,
            size_t ave_threshold_index = 1, bool server_variant = false);
  /// flow_gt / flow_pred: [X*Y*Z][2] float32 grids (m/s), read at each row's hit voxel.
  void update(const RayHit* gt, const RayHit* pred, size_t n, const float* flow_gt, const float* flow_pred);
  void merge(const FlowTally& o);
  FlowResult compute(const std::vector<int>& evaluated) const;
  nlohmann::json to_json() const;
  static FlowTally from_json(const nlohmann::json& j, const std::string& where);
  bool operator==(const FlowTally& o) const;

 private:
  int num_ids_ = 0, free_id_ = 0;
  std::vector<double> thresholds_;
  std::vector<int> flow_ids_;
  size_t ave_t_ = 1;
  bool server_ = false;
  std::vector<FixedSum> sum_;  // [t][c]
  std::vector<uint64_t> cnt_;  // [t][c]
};

/// OccScore = 0.9 * RayIoU + 0.1 * max(1 - mAVE, 0).
double occ_score(double ray_iou, double mave);

/// float32 -> IEEE half (round to nearest even) -> float32.
float round_to_half(float x);

}  // namespace hocc::metrics
