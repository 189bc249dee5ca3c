// The report's differences: each row of a table against its reference row, with the paired
// bootstrap interval over the validation clips and the probability of improvement of
// `hocc compare` (metrics/compare.h), so that a reader sees which differences the clips resolve.
#include <cmath>

#include "core/error.h"
#include "metrics/compare.h"
#include "render/report_page.h"
#include "render/report_sections.h"

namespace hocc::render::report {

namespace {

metrics::CompareSide side_of(const Run& r) {
  metrics::CompareSide s;
  s.name = r.name;
  if (r.seed_results.empty()) {
    s.results = {r.result};
    s.where = {r.result_path.string()};
  } else {
    s.results = r.seed_results;
    for (const auto& p : r.seed_paths) s.where.push_back(p.string());
  }
  return s;
}

std::string signed_pp(double fraction) {
  if (!std::isfinite(fraction)) return "-";
  const double v = 100 * fraction;
  return (v >= 0 ? "+" : "") + fmt(v, 2);
}

// "+1.23 [+0.40, +2.10]": the difference and, when there is one, its interval (pp).
std::string difference_text(const metrics::MetricComparison& mc) {
  std::string t = signed_pp(mc.diff);
  if (std::isfinite(mc.ci_lo)) t += " [" + signed_pp(mc.ci_lo) + ", " + signed_pp(mc.ci_hi) + "]";
  return t;
}

}  // namespace

void differences_table(Page& page, const Run& ref, const std::vector<const Run*>& others, const std::string& id,
                       const std::string& title) {
  // Results without per-clip counts (written by hand, not by `hocc eval`) cannot be paired.
  if (!ref.result.contains("counts")) return;  // (a multi-seed mean keeps its first seed's counts)
  std::vector<const Run*> rows;
  for (const Run* r : others)
    if (r != &ref) rows.push_back(r);
  if (rows.empty()) return;
  Table t;
  t.id = id;
  t.title = title;
  t.caption = "Each row minus " + ref.name +
              ", in percentage points, with its 95 % interval (paired percentile bootstrap over the validation "
              "clips, a row of several seeds as their mean, docs/METRICS.md); P = probability of improvement over "
              "the clips. A difference is resolved "
              "when its interval excludes 0; the others are not differences that these clips can show.";
  t.header = {"Run"};
  std::vector<const char*> metrics_shown{"mIoU", "RayIoU", "geometric_IoU"};
  if (ref.result.contains("RayPQ")) metrics_shown.push_back("RayPQ");  // ground truth with instances
  for (const char* k : metrics_shown)
    t.header.push_back(std::string("delta ") + k), t.header.push_back("P " + std::string(k));
  t.header.push_back("resolved");
  t.best.assign(t.header.size(), 0);
  for (const Run* r : rows) {
    std::vector<TableCell> row{text_cell(r->name)};
    try {
      const metrics::Comparison c = metrics::compare_results(side_of(ref), side_of(*r));
      std::string resolved;
      for (const char* k : metrics_shown) {
        const metrics::MetricComparison* mc = c.find(k);
        if (!mc) {
          row.push_back(text_cell("")), row.push_back(text_cell(""));
          continue;
        }
        row.push_back(text_cell(difference_text(*mc)));
        row.push_back(num_cell(mc->p_improvement, 2));
        if (mc->resolved()) resolved += (resolved.empty() ? "" : ", ") + std::string(k);
      }
      row.push_back(text_cell(std::isfinite(c.metrics.front().ci_lo) ? (resolved.empty() ? "none" : resolved)
                                                                     : "n/a (< 2 clips)"));
    } catch (const InputError& e) {
      // Results scored on other clips or rules do not pair; the row says so instead of a number.
      for (size_t k = 1; k + 1 < t.header.size(); ++k) row.push_back(text_cell(""));
      row.push_back(text_cell(std::string("not paired: ") + e.what()));
    }
    t.rows.push_back(row);
  }
  page.add_table(t);
}

std::vector<FindingCheck> check_findings(const Manifest& m) {
  auto run_named = [&](const std::string& n) -> const Run* {
    for (const Run& r : m.runs)
      if (r.name == n) return &r;
    return nullptr;
  };
  std::vector<FindingCheck> out;
  for (const Finding& f : m.findings) {
    const Run *b = run_named(f.better), *w = run_named(f.worse);
    std::string error;
    metrics::Comparison c;
    try {
      c = metrics::compare_results(side_of(*w), side_of(*b));
    } catch (const InputError& e) {
      error = e.what();
    }
    for (const std::string& k : f.metrics) {
      FindingCheck fc;
      fc.finding = &f;
      fc.metric = k;
      const metrics::MetricComparison* mc = c.find(k);
      fc.difference = mc ? difference_text(*mc) : "";
      if (!mc || !std::isfinite(mc->ci_lo)) {
        fc.verdict = error.empty() ? "not measured (no interval)" : "not measured: " + error;
      } else {
        fc.p_improvement = mc->p_improvement;
        fc.verdict = mc->ci_lo > 0 ? "holds" : (mc->ci_hi < 0 ? "reversed" : "unresolved");
      }
      out.push_back(fc);
    }
  }
  return out;
}

std::string findings_count(const std::vector<FindingCheck>& checks) {
  size_t holds = 0, reversed = 0;
  for (const auto& c : checks) holds += c.verdict == "holds", reversed += c.verdict == "reversed";
  return "Of " + std::to_string(checks.size()) + " checks of the report's orderings: " + std::to_string(holds) +
         " hold, " + std::to_string(reversed) + " reversed, " + std::to_string(checks.size() - holds - reversed) +
         " unresolved.";
}

void findings_section(const Manifest& m, Page& page) {
  if (m.findings.empty()) return;
  const std::vector<FindingCheck> checks = check_findings(m);
  Table t;
  t.id = "findings";
  t.title = "Findings of the report, checked";
  t.caption =
      "Each claim says that one run scores above another. hocc's difference (better minus worse, percentage "
      "points) with its 95 % paired bootstrap interval over the validation clips: it holds when the interval is "
      "above 0, is reversed when it is below 0, and is unresolved otherwise (these clips cannot tell).";
  t.header = {"Claim", "Metric", "Report", "hocc: better - worse", "P(better > worse)", "Verdict"};
  t.best.assign(t.header.size(), 0);
  for (const FindingCheck& c : checks) {
    const Finding& f = *c.finding;
    t.rows.push_back({text_cell(f.claim + " (" + f.better + " > " + f.worse + ")"), text_cell(c.metric),
                      text_cell(f.report), text_cell(c.difference),
                      std::isfinite(c.p_improvement) ? num_cell(c.p_improvement, 2) : text_cell(""),
                      text_cell(c.verdict)});
  }
  page.body << "<section id=\"findings\"><h2>Findings</h2>\n<p>" << html_escape(findings_count(checks)) << "</p>\n";
  page.add_table(t);
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
