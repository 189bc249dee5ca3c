// hocc compare's statistics (metrics/compare.h): paired bootstrap intervals over clips, seeds
// pooled, rliable's probability of improvement, and the refusals of results that do not pair.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "metrics/compare.h"
#include "metrics/evaluator.h"
#include "common/scored_results.h"

using namespace hocc;
using namespace hocc::metrics;

namespace {

using test::scored_result;
using test::tiny_metric_config;
using test::wrong_at_rate;

CompareSide side(const std::string& name, std::vector<nlohmann::json> results) {
  CompareSide s;
  s.name = name;
  s.results = std::move(results);
  return s;
}

}  // namespace

TEST(Compare, IdenticalSidesDifferByExactlyNothing) {
  const MetricConfig c = tiny_metric_config();
  const nlohmann::json r = scored_result(c, 4, wrong_at_rate(30, 0));
  const Comparison cmp = compare_results(side("a", {r}), side("b", {r}));
  ASSERT_EQ(cmp.metrics.size(), 3u);
  EXPECT_EQ(cmp.metrics[0].metric, "mIoU");
  EXPECT_EQ(cmp.metrics[1].metric, "RayIoU");
  EXPECT_EQ(cmp.metrics[2].metric, "geometric_IoU");
  for (const MetricComparison& m : cmp.metrics) {
    EXPECT_EQ(m.diff, 0.0);
    EXPECT_EQ(m.ci_lo, 0.0);
    EXPECT_EQ(m.ci_hi, 0.0);
    EXPECT_FALSE(m.resolved());
    EXPECT_DOUBLE_EQ(m.p_improvement, 0.5);  // every pair a tie
    EXPECT_TRUE(std::isnan(m.a_sd));         // one seed: no spread
  }
  EXPECT_DOUBLE_EQ(cmp.metrics[0].a_mean, r["mIoU"].get<double>());
}

TEST(Compare, AClearImprovementIsResolvedAndSwappingNegatesIt) {
  const MetricConfig c = tiny_metric_config();
  const std::vector<nlohmann::json> worse{scored_result(c, 5, wrong_at_rate(40, 0)),
                                          scored_result(c, 5, wrong_at_rate(40, 3))};
  const std::vector<nlohmann::json> better{scored_result(c, 5, wrong_at_rate(5, 1)),
                                           scored_result(c, 5, wrong_at_rate(5, 2))};
  const Comparison ab = compare_results(side("worse", worse), side("better", better));
  const Comparison ba = compare_results(side("better", better), side("worse", worse));
  EXPECT_EQ(ab.a_seeds, 2u);
  EXPECT_EQ(ab.clips, 5u);
  for (size_t m = 0; m < ab.metrics.size(); ++m) {
    const MetricComparison &x = ab.metrics[m], &y = ba.metrics[m];
    SCOPED_TRACE(x.metric);
    EXPECT_GT(x.diff, 0.0);
    EXPECT_GT(x.ci_lo, 0.0);
    EXPECT_TRUE(x.resolved());
    EXPECT_GE(x.p_improvement, 0.9);  // RayIoU ties on a clip or two of this small grid
    EXPECT_GT(x.a_sd, 0.0);           // two seeds that differ
    // The side means are the means of each seed's whole-split metric.
    EXPECT_DOUBLE_EQ(x.b_mean, 0.5 * (x.b[0] + x.b[1]));
    EXPECT_DOUBLE_EQ(y.diff, -x.diff);
    EXPECT_DOUBLE_EQ(y.ci_lo, -x.ci_hi);  // the same resampled clips on both orders
    EXPECT_NEAR(y.p_improvement, 1.0 - x.p_improvement, 1e-12);
  }
  EXPECT_DOUBLE_EQ(ab.metrics[0].p_improvement, 1.0);
  EXPECT_DOUBLE_EQ(ab.metrics[0].a[0], worse[0]["mIoU"].get<double>());
  EXPECT_DOUBLE_EQ(ab.metrics[1].b[1], better[1]["RayIoU"].get<double>());
  EXPECT_DOUBLE_EQ(ab.metrics[2].a[1], worse[1]["geometric_IoU"].get<double>());
  // Same inputs and seed, same bytes; another seed, other resamples.
  EXPECT_EQ(ab.to_json().dump(), compare_results(side("worse", worse), side("better", better)).to_json().dump());
  CompareOptions other;
  other.seed = 7;
  EXPECT_NE(ab.to_json().dump(), compare_results(side("worse", worse), side("better", better), other).to_json().dump());
}

TEST(Compare, AnIntervalThatStraddlesZeroIsNotResolved) {
  // B is better on some clips and worse on others: the bootstrap interval contains 0.
  const MetricConfig c = tiny_metric_config();
  auto a = [](size_t i, int f) { return (i * 13 + size_t(f) * 7) % 100 < (f / 3 % 2 ? 10u : 40u); };
  auto b = [](size_t i, int f) { return (i * 13 + size_t(f) * 7) % 100 < (f / 3 % 2 ? 40u : 11u); };
  const Comparison cmp = compare_results(side("a", {scored_result(c, 6, a)}), side("b", {scored_result(c, 6, b)}));
  const MetricComparison& m = cmp.metrics[0];
  EXPECT_LT(m.ci_lo, 0.0);
  EXPECT_GT(m.ci_hi, 0.0);
  EXPECT_FALSE(m.resolved());
  EXPECT_GT(m.p_improvement, 0.2);
  EXPECT_LT(m.p_improvement, 0.8);
  EXPECT_NE(cmp.table().find("no"), std::string::npos);
}

TEST(Compare, RefusesResultsThatDoNotPair) {
  const MetricConfig c = tiny_metric_config();
  const nlohmann::json r = scored_result(c, 3, wrong_at_rate(20, 0));
  // Other clips.
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {scored_result(c, 3, wrong_at_rate(20, 0), "train_")})),
               InputError);
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {scored_result(c, 2, wrong_at_rate(20, 0))})), InputError);
  // Another metric configuration.
  MetricConfig other = c;
  other.mask = MaskPolicy::kCamera;
  nlohmann::json r2 = r;
  r2["config"] = other.to_json();
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {r2})), InputError);
  // One shard of an evaluation.
  nlohmann::json shard = r;
  shard["shard"] = "0/2";
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {shard})), InputError);
  // Not a result; an empty side.
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {nlohmann::json{{"format", "x"}}})), InputError);
  EXPECT_THROW(compare_results(side("a", {r}), side("b", {})), InputError);
  // One clip: no interval, and the table says why.
  const nlohmann::json one = scored_result(c, 1, wrong_at_rate(20, 0));
  const Comparison single = compare_results(side("a", {one}), side("b", {one}));
  EXPECT_TRUE(std::isnan(single.metrics[0].ci_lo));
  EXPECT_NE(single.table().find("< 2 clips"), std::string::npos);
}
