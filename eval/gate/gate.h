// The regression gate: compares an `hocc eval` result with a committed baseline result, check by
// check, as a CI job that gates model changes would (docs/GATES.md).
//
// A gate config (configs/gates/*.yaml) lists checks on metrics of the result JSON. A metric is
// named by a JSON pointer into the result without the leading slash ("mIoU", "IoU/floor",
// "bands/0-2m/RayIoU"); a last component "*" expands to every key of that object in the baseline
// ("IoU/*": each class). Every metric of `hocc eval` is a fraction in [0, 1]; thresholds are
// written in percentage points / percent, as the report prints them.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace hocc::gate {

/// One rule of a gate config. At least one of the thresholds is set.
struct Check {
  std::string metric;                 ///< JSON pointer without the leading '/', may end in "/*"
  std::optional<double> max_drop_pp;  ///< fail when (baseline - result) * 100 > this (percentage points)
  std::optional<double> min_pct;      ///< fail when result * 100 < this (percent)
};

struct GateConfig {
  std::string file;  ///< where it was read from (messages)
  std::vector<Check> checks;
  /// JSON pointers (without '/') that must be equal in result and baseline for the comparison to
  /// mean anything: by default the metric configuration (grid, classes, mask, rays, NaN rule) and
  /// the preset.
  std::vector<std::string> same = {"preset", "config"};
  /// Also require the same number of evaluated frames and clips ("frames/evaluated", "frames/clips").
  bool same_frames = true;
};

/// Reads and validates a gate config (strict: unknown keys, a check without a threshold, a
/// negative threshold are errors naming the file and key).
GateConfig load_gate_config(const std::filesystem::path& path);
GateConfig parse_gate_config(const std::string& yaml_text, const std::string& source);

/// The outcome of one check on one metric (a "*" check gives one outcome per key).
struct CheckOutcome {
  std::string metric;              ///< expanded pointer, without '/'
  std::optional<double> baseline;  ///< fraction; empty when the metric is null (undefined) there
  std::optional<double> result;
  std::string rule;  ///< "drop <= 0.50 pp", "drop <= 0.50 pp, >= 3.00 %"
  bool pass = true;
  std::string reason;  ///< why it failed, or a note ("undefined in both")
};

struct GateOutcome {
  std::string config_file, baseline_file, result_file;
  std::vector<CheckOutcome> checks;
  bool pass = true;
  size_t failed() const;
  /// {"format": "hocc-gate/1", "pass", "config", "baseline", "result", "checks": [...]} with
  /// values in fractions as in the result files.
  nlohmann::json to_json() const;
  /// A fixed-width table (values in percent) and a last line "gate: PASS ..." or "gate: FAIL ...".
  std::string format_table() const;
};

/// Runs every check. Throws hocc::InputError when the two files are not comparable (a `same`
/// pointer differs or is missing), when a metric is missing or not a number / null, naming the
/// file and the pointer. Regressions are not errors: they are failed checks.
GateOutcome run_gate(const GateConfig& config, const nlohmann::json& baseline, const std::string& baseline_file,
                     const nlohmann::json& result, const std::string& result_file);

}  // namespace hocc::gate
