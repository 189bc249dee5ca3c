// A whole evaluation: metric configuration (presets / YAML), per-clip accumulators, the result
// JSON (schema in docs/METRICS.md), exact merging of shards and bootstrap confidence intervals.
//
// Everything accumulated is counts (ConfusionAccumulator, RayTally), kept per clip so that
// shards merge exactly and the bootstrap can resample clips.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/grid.h"
#include "metrics/confusion.h"
#include "metrics/ray_cast.h"
#include "metrics/ray_iou.h"

namespace hocc::metrics {

/// A named set of RayIoU thresholds on the same cast rows ("RayIoU" 1/2/4 m, "RayIoU-fine" ...).
struct RayVariant {
  std::string name;
  std::vector<double> thresholds_m;
};

/// Distance band [min_m, max_m) of the xy distance from the ego origin: of the voxel centre for
/// mIoU, of the ground-truth ray end point (origin + depth * direction) for RayIoU.
struct DistanceBand {
  double min_m = 0, max_m = 0;
  std::string name() const;  ///< "0-2m"
};

struct MetricConfig {
  std::string preset = "custom";
  GridSpec grid = GridSpec::occ3d();
  std::vector<std::string> class_names;
  int free_id = 17;
  std::vector<int> evaluated;
  MaskPolicy mask = MaskPolicy::kCamera;
  NanRule nan_rule = NanRule::kCvpr2023;
  // rays
  bool rays = true;
  nlohmann::json pattern_spec = "sparseocc";  ///< as given in the config (recorded in results)
  RayPattern pattern = RayPattern::sparseocc();
  std::vector<RayVariant> ray_variants{{"RayIoU", {1, 2, 4}}};
  OriginPrecision origin_precision = OriginPrecision::kFloat64;
  double origin_limit_m = 39.0;  ///< |x|, |y| < limit for pose-derived origins
  size_t max_origins = 8;
  std::vector<Eigen::Vector3d> fixed_origins;  ///< used when a frame has neither given nor pose origins
  /// RayPQ's thing classes (rays.things, by name): their ground-truth instances are separate
  /// segments; every other class is one segment per frame. RayPQ is computed on the frames whose
  /// ground truth has `instances` (reported when all have), for any list, empty included.
  std::vector<int> thing_ids;
  std::vector<DistanceBand> bands;
  int bootstrap_resamples = 1000;
  uint64_t bootstrap_seed = 0;

  int num_ids() const { return static_cast<int>(class_names.size()); }
  /// configs/metrics/<name>.yaml of the source tree (occ3d, humanoid, ...).
  static MetricConfig preset_named(const std::string& name);
  /// Reads a metric config YAML (schema in docs/METRICS.md); errors name file and key.
  static MetricConfig load(const std::filesystem::path& yaml);
  nlohmann::json to_json() const;
  static MetricConfig from_json(const nlohmann::json& j, const std::string& where);
};

/// One frame to evaluate. Arrays are X*Y*Z x-major (grid of the config); masks may be null when
/// the mask policy does not use them. Origins: ego frame, metres (ignored when rays are off).
struct FrameInput {
  std::string clip, frame;
  const uint8_t* gt = nullptr;
  const uint8_t* pred = nullptr;
  const uint8_t* mask_camera = nullptr;
  const uint8_t* mask_lidar = nullptr;
  /// Instance ids (X*Y*Z, 0 = none) for RayPQ: the ground truth's (null: the frame has none and
  /// adds nothing to RayPQ) and the prediction's (null: the 6-connected components of each thing
  /// class of `pred`, metrics/instances.h).
  const int32_t* inst_gt = nullptr;
  const int32_t* inst_pred = nullptr;
  std::vector<Eigen::Vector3d> origins;
};

/// Accumulators of one clip.
struct ClipAccumulators {
  uint64_t frames = 0;
  ConfusionAccumulator confusion;
  std::vector<RayTally> rays;  ///< per ray variant
  std::vector<ConfusionAccumulator> band_confusion;
  std::vector<RayTally> band_rays;  ///< per band, thresholds of the first variant
  RayPQTally ray_pq;                ///< thresholds of the first variant (when rays are on)
  uint64_t ray_pq_frames = 0;       ///< frames whose ground truth had instances (added to ray_pq)
  void merge(const ClipAccumulators& o);
  nlohmann::json to_json() const;
  static ClipAccumulators from_json(const nlohmann::json& j, const std::string& where);
};

class Evaluator {
 public:
  explicit Evaluator(MetricConfig cfg);
  const MetricConfig& config() const { return cfg_; }
  /// Adds one frame (thread-compatible, not thread-safe). Ray casting uses `threads` threads.
  void add_frame(const FrameInput& f, int threads = 0);
  void add_skipped(const std::string& what) { skipped_.push_back(what); }
  void set_shard(const std::string& s) { shard_ = s; }
  /// The result document (docs/METRICS.md).
  nlohmann::json result() const;
  /// Rebuilds an evaluator from result documents (same configuration) and merges their counts.
  static Evaluator merge_results(const std::vector<nlohmann::json>& results, const std::vector<std::string>& where);
  const std::map<std::string, ClipAccumulators>& clips() const { return clips_; }

 private:
  MetricConfig cfg_;
  std::map<std::string, ClipAccumulators> clips_;
  std::vector<std::string> skipped_;
  std::string shard_;
  std::vector<uint8_t> voxel_band_;  // band index per voxel (255 = none)
  ClipAccumulators fresh() const;
};

/// Reads the result document of `hocc eval` at `path` ("what" names it in errors: "result",
/// "baseline"); InputError naming the file when it is missing, not JSON or not a result.
nlohmann::json read_result_file(const std::filesystem::path& path, const std::string& what = "result");

/// "i/N" (decimal digits only) -> {i, N} with 0 <= i < N; InputError "--shard '<s>': ..." else.
std::pair<size_t, size_t> parse_shard(const std::string& s);

/// Human-readable table of a result document.
std::string format_table(const nlohmann::json& result);

/// A value for a result document: null for NaN (JSON has no NaN).
nlohmann::json num_or_null(double v);

/// Threshold as used in key names: 1 -> "1", 0.25 -> "0.25".
std::string threshold_key(double t);

}  // namespace hocc::metrics
