// The report's Vega-Lite chart specs, each built from its data rows (an array of flat JSON
// objects, values in % unless said otherwise). The page inlines them and vega-embed draws them
// (render/assets/page/report.js). Internal to render/report*.cpp.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hocc::render::report {

/// The part every spec shares: schema, title, white background, font.
nlohmann::json vl_base(const std::string& title);

/// Rows {run, band, order, metric, value}: one line per run over the distance bands (in `order`),
/// a panel per metric (mIoU, RayIoU).
nlohmann::json bands_spec(const nlohmann::json& rows);
/// Rows {run, method, modality, params_m, metric, value}: metric against parameters (millions),
/// labelled by method, a panel per metric.
nlohmann::json params_spec(const nlohmann::json& rows);
/// Rows {run, class, IoU}: grouped bars, classes in the order given; the width grows with
/// classes x runs.
nlohmann::json per_class_spec(const nlohmann::json& rows, const std::vector<std::string>& classes, size_t runs);
/// Rows {run, metric, value[, lo, hi]}: bars with the 95% interval as whiskers, a panel per metric.
nlohmann::json ci_spec(const nlohmann::json& rows);
/// Rows {run, series, step, value} (values as logged): one panel per series, three to a row, a
/// line per run; `points` marks each logged step.
nlohmann::json series_spec(const std::string& title, const nlohmann::json& rows, bool points);
/// Rows {metric, value, order, run, x}: the ablation curve over `variable` (numeric: quantitative
/// axis, else ordinal in `order`), a line per metric.
nlohmann::json ablation_spec(const std::string& title, const std::string& variable, bool numeric,
                             const nlohmann::json& rows);
/// Rows {class, share, color}: bars of each class's share of occupied voxels (%, log scale) in the
/// class's palette colour ("#rrggbb").
nlohmann::json class_frequency_spec(const nlohmann::json& rows);

}  // namespace hocc::render::report
