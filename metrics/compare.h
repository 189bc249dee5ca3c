// Paired comparison of two predictors scored on the same validation clips (docs/METRICS.md,
// "Comparing two results"): the difference B - A of each headline metric with a 95 % percentile
// bootstrap interval over clips (the same resampled clips for both sides, pooled over seeds) and
// the probability of improvement P(B > A) as the rliable library defines it, with the clips as its
// tasks.
//
// Each side is one or more `hocc eval` result documents, one per training seed of that predictor.
// Every document must have the same metric configuration and the same clips: a difference is
// only paired when both sides were scored on the same frames with the same rules.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hocc::metrics {

struct CompareOptions {
  int resamples = 2000;  ///< bootstrap resamples of the clips
  uint64_t seed = 0;     ///< the resampling stream (same seed, same bytes)
};

/// One side of a comparison: a name for tables and its result documents (one per seed).
struct CompareSide {
  std::string name;
  std::vector<nlohmann::json> results;
  std::vector<std::string> where;  ///< file names for errors, aligned with results
};

/// The comparison of one metric (values are fractions, as in the result documents).
struct MetricComparison {
  std::string
      metric;  ///< "mIoU", "RayIoU" (the first ray variant's name), "geometric_IoU", "RayPQ" (when both sides have it)
  std::vector<double> a, b;  ///< per seed, on every clip
  double a_mean = 0, b_mean = 0;
  double a_sd = 0, b_sd = 0;    ///< sample standard deviation over seeds (NaN with one seed)
  double diff = 0;              ///< b_mean - a_mean
  double ci_lo = 0, ci_hi = 0;  ///< 95 % percentile bootstrap interval of diff (NaN with < 2 clips)
  double p_improvement = 0;     ///< P(B > A): mean over clips of P(score of a B seed > that of an A seed)
  /// The interval excludes 0.
  bool resolved() const { return ci_lo > 0 || ci_hi < 0; }
};

struct Comparison {
  std::string a_name, b_name;
  size_t clips = 0, a_seeds = 0, b_seeds = 0;
  CompareOptions options;
  std::vector<MetricComparison> metrics;
  /// The comparison of `metric` ("mIoU", "RayIoU", "geometric_IoU"), nullptr when not compared.
  const MetricComparison* find(const std::string& metric) const;
  nlohmann::json to_json() const;
  /// A plain-text table (values in %, differences in percentage points).
  std::string table() const;
};

/// Compares B against A. Throws InputError (naming the file) when a document is not a metrics
/// result, when the metric configurations differ or when the clip sets differ.
Comparison compare_results(const CompareSide& a, const CompareSide& b, const CompareOptions& opt = {});

}  // namespace hocc::metrics
