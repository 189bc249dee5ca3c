// Small statistics shared by the evaluator, the runners and the annotation reports.
#pragma once

#include <vector>

namespace hocc {

/// The q-quantile (q in [0, 1]) of the non-NaN values of v, numpy's default rule (linear
/// interpolation between the closest ranks); NaN when no value is left.
double percentile(std::vector<double> v, double q);

/// The mean of the non-NaN values of v; NaN when there is none.
double nan_mean(const std::vector<double>& v);

/// The sample standard deviation (n - 1) of the non-NaN values of v; NaN with fewer than two.
double nan_sample_sd(const std::vector<double>& v);

}  // namespace hocc
