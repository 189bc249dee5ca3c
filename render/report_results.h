// Reading the numbers of `hocc eval` results (docs/METRICS.md) for the report's tables and charts.
// Results are read leniently here (an absent field is NaN, shown "-"): read_manifest has checked
// the fields every result must have. Metrics are fractions (0..1). Internal to render/report*.cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/report_manifest.h"

namespace hocc::render::report {

/// `j[key]`, or nullptr when `j` is not an object or has no such key.
const nlohmann::json* jptr(const nlohmann::json& j, const std::string& key);
/// The number `*j`, NaN when `j` is null or not a number.
double json_num(const nlohmann::json* j);

/// Evaluated class names over the runs, in id order of each result, first appearance first:
/// config.classes.names[evaluated], else the keys of IoU without the free class.
std::vector<std::string> class_columns(const std::vector<const Run*>& runs);
/// "RayIoU", "RayIoU@1", "RayIoU-fine@0.25" ... present in any result: the plain RayIoU variant
/// first, each variant's thresholds ascending (metres).
std::vector<std::string> ray_columns(const std::vector<const Run*>& runs);

/// A top-level metric of the result (fraction), NaN when absent.
double result_metric(const Run& r, const std::string& key);
/// IoU of one class (fraction), NaN when absent.
double class_iou(const Run& r, const std::string& cls);
/// The bootstrap 95% interval [lo, hi] of a metric (fractions), NaNs when the result has none.
std::pair<double, double> ci_of(const Run& r, const std::string& metric);

/// A JSON value as table text: strings bare, integers exact, other numbers in shortest form.
std::string setting_text(const nlohmann::json& v);
/// Value of an ablation variable for a run: frames, params_m, modality, method or a settings key
/// ("settings.<key>" or "<key>"); null when the run has none.
nlohmann::json variable_value(const Run& r, const std::string& var);

}  // namespace hocc::render::report
