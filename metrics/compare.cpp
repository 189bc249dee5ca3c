#include "metrics/compare.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/stats.h"
#include "metrics/evaluator.h"

namespace hocc::metrics {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One scored run: its per-clip counts in clip-name order.
struct Run {
  std::vector<ClipAccumulators> clips;
};

/// The headline metrics of a sum of clip counts: mIoU, (with rays) the first ray variant's
/// RayIoU, geometric IoU and (with `ray_pq`) RayPQ, as the result document computes them.
std::vector<double> headline(const ClipAccumulators& a, const MetricConfig& cfg, bool ray_pq) {
  const ConfusionResult c = a.confusion.compute(cfg.evaluated, cfg.nan_rule);
  std::vector<double> v{c.miou};
  if (cfg.rays) v.push_back(a.rays.front().compute(cfg.evaluated).ray_iou);
  v.push_back(c.geometric_iou);
  if (ray_pq) v.push_back(a.ray_pq.compute(cfg.evaluated).ray_pq);
  return v;
}

/// True when every clip of every run had instances in all its frames (RayPQ is then defined for
/// any resample of the clips).
bool all_have_ray_pq(const std::vector<Run>& runs) {
  for (const Run& r : runs)
    for (const ClipAccumulators& c : r.clips)
      if (c.rays.empty() || c.frames == 0 || c.ray_pq_frames != c.frames) return false;
  return true;
}

/// The counts of clips idx[0], idx[1], ... of a run, summed.
ClipAccumulators summed(const Run& r, const std::vector<size_t>& idx) {
  ClipAccumulators s = r.clips[idx.front()];
  for (size_t k = 1; k < idx.size(); ++k) s.merge(r.clips[idx[k]]);
  return s;
}

/// Reads one side's documents into runs, checking them against the reference configuration and
/// clip names (taken from the first document of side A).
std::vector<Run> read_side(const CompareSide& side, nlohmann::json* config, std::vector<std::string>* clip_names,
                           MetricConfig* cfg) {
  if (side.results.empty()) throw InputError("compare: side " + side.name + " has no result");
  std::vector<Run> runs;
  for (size_t i = 0; i < side.results.size(); ++i) {
    const nlohmann::json& r = side.results[i];
    const std::string& where = i < side.where.size() ? side.where[i] : side.name;
    if (!r.is_object() || !r.contains("format") || r["format"] != "hocc-metrics-result/1")
      throw InputError(where_what(where, "not a hocc metrics result (format key)"));
    if (r.contains("shard"))
      throw InputError(
          where_what(where, "shard: one shard of an evaluation (merge the shards with `hocc merge` first)"));
    if (!r.contains("config") || !r.contains("counts"))
      throw InputError(where_what(where, "no config or counts (a result of `hocc eval` is needed)"));
    if (config->is_null()) {
      *config = r["config"];
      *cfg = MetricConfig::from_json(*config, where);
    } else if (r["config"] != *config) {
      throw InputError(where_what(where, "metric configuration differs from the first result; not comparable"));
    }
    const Evaluator e = Evaluator::merge_results({r}, {where});
    std::vector<std::string> names;
    Run run;
    for (const auto& [name, acc] : e.clips()) {
      names.push_back(name);
      run.clips.push_back(acc);
    }
    if (names.empty()) throw InputError(where_what(where, "counts.per_clip: no clip was scored"));
    if (clip_names->empty()) *clip_names = names;
    if (names != *clip_names)
      throw InputError(where_what(where,
                                  "counts.per_clip: its clips differ from the first result's; a paired "
                                  "comparison needs the same validation clips"));
    runs.push_back(std::move(run));
  }
  return runs;
}

std::string pct(double v, bool sign = false) {
  if (std::isnan(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, sign ? "%+.2f" : "%.2f", 100.0 * v);
  return b;
}

}  // namespace

Comparison compare_results(const CompareSide& a, const CompareSide& b, const CompareOptions& opt) {
  if (opt.resamples < 0) throw InputError("compare: resamples must be >= 0");
  nlohmann::json config;
  std::vector<std::string> clip_names;
  MetricConfig cfg;
  const std::vector<Run> ra = read_side(a, &config, &clip_names, &cfg);
  const std::vector<Run> rb = read_side(b, &config, &clip_names, &cfg);
  const size_t n = clip_names.size();

  Comparison out;
  out.a_name = a.name;
  out.b_name = b.name;
  out.clips = n;
  out.a_seeds = ra.size();
  out.b_seeds = rb.size();
  out.options = opt;
  std::vector<std::string> metric_names{"mIoU"};
  if (cfg.rays) metric_names.push_back(cfg.ray_variants.front().name);
  metric_names.push_back("geometric_IoU");
  const bool ray_pq = all_have_ray_pq(ra) && all_have_ray_pq(rb);
  if (ray_pq) metric_names.push_back("RayPQ");
  const size_t M = metric_names.size();

  std::vector<size_t> all(n);
  for (size_t k = 0; k < n; ++k) all[k] = k;
  // Per seed on every clip, and per seed on each clip alone (the tasks of P(B > A)).
  auto scores = [&](const std::vector<Run>& runs, std::vector<std::vector<double>>* whole,
                    std::vector<std::vector<std::vector<double>>>* per_clip) {
    whole->assign(M, {});
    per_clip->assign(M, std::vector<std::vector<double>>(n));
    for (const Run& r : runs) {
      const std::vector<double> w = headline(summed(r, all), cfg, ray_pq);
      for (size_t m = 0; m < M; ++m) (*whole)[m].push_back(w[m]);
      for (size_t k = 0; k < n; ++k) {
        const std::vector<double> c = headline(r.clips[k], cfg, ray_pq);
        for (size_t m = 0; m < M; ++m) (*per_clip)[m][k].push_back(c[m]);
      }
    }
  };
  std::vector<std::vector<double>> wa, wb;
  std::vector<std::vector<std::vector<double>>> ca, cb;
  scores(ra, &wa, &ca);
  scores(rb, &wb, &cb);

  // Paired bootstrap: one draw of clips per resample, used by every run of both sides; each
  // side's value is its mean over seeds.
  std::vector<std::vector<double>> diffs(M);
  if (n >= 2) {
    std::mt19937_64 rng(opt.seed);
    std::vector<size_t> idx(n);
    for (int s = 0; s < opt.resamples; ++s) {
      for (size_t k = 0; k < n; ++k) idx[k] = size_t(rng() % n);
      std::vector<std::vector<double>> va(M), vb(M);
      for (const Run& r : ra) {
        const std::vector<double> v = headline(summed(r, idx), cfg, ray_pq);
        for (size_t m = 0; m < M; ++m) va[m].push_back(v[m]);
      }
      for (const Run& r : rb) {
        const std::vector<double> v = headline(summed(r, idx), cfg, ray_pq);
        for (size_t m = 0; m < M; ++m) vb[m].push_back(v[m]);
      }
      for (size_t m = 0; m < M; ++m) diffs[m].push_back(nan_mean(vb[m]) - nan_mean(va[m]));
    }
  }

  for (size_t m = 0; m < M; ++m) {
    MetricComparison c;
    c.metric = metric_names[m];
    c.a = wa[m];
    c.b = wb[m];
    c.a_mean = nan_mean(c.a);
    c.b_mean = nan_mean(c.b);
    c.a_sd = nan_sample_sd(c.a);
    c.b_sd = nan_sample_sd(c.b);
    c.diff = c.b_mean - c.a_mean;
    c.ci_lo = diffs[m].empty() ? kNaN : percentile(diffs[m], 0.025);
    c.ci_hi = diffs[m].empty() ? kNaN : percentile(diffs[m], 0.975);
    // rliable's probability of improvement with the clips as tasks: per clip, the share of
    // (A seed, B seed) pairs in which B scores higher (ties count half); then the mean over clips.
    double p_sum = 0;
    size_t tasks = 0;
    for (size_t k = 0; k < n; ++k) {
      double wins = 0;
      size_t pairs = 0;
      for (double x : ca[m][k])
        for (double y : cb[m][k]) {
          if (std::isnan(x) || std::isnan(y)) continue;
          wins += y > x ? 1.0 : (y == x ? 0.5 : 0.0);
          ++pairs;
        }
      if (pairs) p_sum += wins / double(pairs), ++tasks;
    }
    c.p_improvement = tasks ? p_sum / double(tasks) : kNaN;
    out.metrics.push_back(std::move(c));
  }
  return out;
}

const MetricComparison* Comparison::find(const std::string& metric) const {
  for (const MetricComparison& m : metrics)
    if (m.metric == metric) return &m;
  return nullptr;
}

nlohmann::json Comparison::to_json() const {
  nlohmann::json j;
  j["format"] = "hocc-compare/1";
  j["a"] = {{"name", a_name}, {"seeds", a_seeds}};
  j["b"] = {{"name", b_name}, {"seeds", b_seeds}};
  j["clips"] = clips;
  j["method"] =
      "paired percentile bootstrap over validation clips (the same resampled clips for both sides, each side the "
      "mean over its seeds); probability of improvement as in rliable, the clips as tasks";
  j["resamples"] = options.resamples;
  j["seed"] = options.seed;
  nlohmann::json ms = nlohmann::json::object();
  for (const MetricComparison& c : metrics) {
    nlohmann::json a = nlohmann::json::array(), b = nlohmann::json::array();
    for (double v : c.a) a.push_back(num_or_null(v));
    for (double v : c.b) b.push_back(num_or_null(v));
    ms[c.metric] = {{"a", a},
                    {"b", b},
                    {"a_mean", num_or_null(c.a_mean)},
                    {"b_mean", num_or_null(c.b_mean)},
                    {"a_sd", num_or_null(c.a_sd)},
                    {"b_sd", num_or_null(c.b_sd)},
                    {"diff", num_or_null(c.diff)},
                    {"ci95", {num_or_null(c.ci_lo), num_or_null(c.ci_hi)}},
                    {"p_improvement", num_or_null(c.p_improvement)},
                    {"resolved", c.resolved()}};
  }
  j["metrics"] = ms;
  return j;
}

std::string Comparison::table() const {
  std::ostringstream o;
  o << b_name << " (B) against " << a_name << " (A): " << clips << " clips, " << a_seeds << " / " << b_seeds
    << " seeds, " << options.resamples << " paired bootstrap resamples of the clips\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %16s %16s %8s %18s %9s  %s\n", "metric (%)", "A mean +- sd", "B mean +- sd",
                "B - A", "95 % CI", "P(B > A)", "resolved");
  o << line;
  for (const MetricComparison& c : metrics) {
    // One seed has no spread to show.
    const std::string am = pct(c.a_mean) + (std::isnan(c.a_sd) ? "" : " +- " + pct(c.a_sd));
    const std::string bm = pct(c.b_mean) + (std::isnan(c.b_sd) ? "" : " +- " + pct(c.b_sd));
    const std::string ci = "[" + pct(c.ci_lo, true) + ", " + pct(c.ci_hi, true) + "]";
    char p[16];
    std::snprintf(p, sizeof p, "%.2f", c.p_improvement);
    std::snprintf(line, sizeof line, "%-14s %16s %16s %8s %18s %9s  %s\n", c.metric.c_str(), am.c_str(), bm.c_str(),
                  pct(c.diff, true).c_str(), ci.c_str(), std::isnan(c.p_improvement) ? "nan" : p,
                  std::isnan(c.ci_lo) ? "n/a (< 2 clips)" : (c.resolved() ? "yes" : "no"));
    o << line;
  }
  return o.str();
}

}  // namespace hocc::metrics
