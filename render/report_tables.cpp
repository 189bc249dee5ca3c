// The report's table sections: benchmark (main table, precision / recall, distance bands), the
// regression gate, ablations and annotation fidelity.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/stats.h"
#include "render/report_charts.h"
#include "render/report_page.h"
#include "render/report_results.h"
#include "render/report_sections.h"

using json = nlohmann::json;

namespace hocc::render::report {

namespace {

void precision_recall_table(Page& page, const std::vector<const Run*>& runs) {
  bool any = false;
  for (auto* r : runs) any |= jptr(r->result, "precision") != nullptr;
  if (!any) return;
  const auto cls = class_columns(runs);
  Table t;
  t.id = "precision_recall";
  t.title = "Per-class precision / recall";
  t.caption = "in %, voxel level under the result's mask policy; geometric IoU = occupied vs free.";
  t.header = {"Run", "geometric IoU"};
  t.best = {0, 1};
  for (const auto& c : cls)
    t.header.push_back(c + " P"), t.header.push_back(c + " R"), t.best.push_back(1), t.best.push_back(1);
  for (const Run* r : runs) {
    std::vector<TableCell> row{text_cell(r->name), pct_cell(result_metric(*r, "geometric_IoU"))};
    const json* p = jptr(r->result, "precision");
    const json* rc = jptr(r->result, "recall");
    for (const auto& c : cls) {
      row.push_back(pct_cell(p ? json_num(jptr(*p, c)) : kNaN));
      row.push_back(pct_cell(rc ? json_num(jptr(*rc, c)) : kNaN));
    }
    t.rows.push_back(row);
  }
  page.add_table(t);
}

void band_table(Page& page, const std::vector<const Run*>& runs) {
  std::vector<std::string> bands;
  for (auto* r : runs)
    if (const json* b = jptr(r->result, "bands"))
      for (auto it = b->begin(); it != b->end(); ++it)
        if (std::find(bands.begin(), bands.end(), it.key()) == bands.end()) bands.push_back(it.key());
  if (bands.empty()) return;
  // Sort bands by their lower bound ("0-2m" < "2-5m" < "5-10m").
  auto lo = [](const std::string& s) {
    try {
      return std::stod(s);
    } catch (...) {
      return 1e300;
    }
  };
  std::stable_sort(bands.begin(), bands.end(), [&](const auto& a, const auto& b) { return lo(a) < lo(b); });
  Table t;
  t.id = "distance_bands";
  t.title = "Metrics per distance band";
  t.caption = "xy distance from the ego; mIoU and RayIoU in % (best per column in bold).";
  t.header = {"Run"};
  t.best = {0};
  for (const auto& b : bands) t.header.push_back("mIoU " + b), t.best.push_back(1);
  for (const auto& b : bands) t.header.push_back("RayIoU " + b), t.best.push_back(1);
  json data = json::array();
  for (const Run* r : runs) {
    std::vector<TableCell> row{text_cell(r->name)};
    const json* bj = jptr(r->result, "bands");
    for (const char* metric : {"mIoU", "RayIoU"})
      for (size_t i = 0; i < bands.size(); ++i) {
        const json* bo = bj ? jptr(*bj, bands[i]) : nullptr;
        const double v = bo ? json_num(jptr(*bo, metric)) : kNaN;
        row.push_back(pct_cell(v));
        if (std::isfinite(v))
          data.push_back({{"run", r->name},
                          {"band", bands[i]},
                          {"order", i},
                          {"metric", metric},
                          {"value", std::round(v * 1e6) / 1e4}});
      }
    t.rows.push_back(row);
  }
  page.add_table(t);
  if (!data.empty())
    page.add_chart({"bands", "", "Metric per distance band (% ; one line per run).", bands_spec(data)});
}

// "3: 0.36 / 0.52": the number of seeds and the sample standard deviation of mIoU and RayIoU over
// them, in percentage points; "1" for a row of one seed.
std::string seed_spread(const Run& r) {
  if (r.seed_results.empty()) return "1";
  std::string s = std::to_string(r.seed_results.size()) + ":";
  for (const char* k : {"mIoU", "RayIoU"}) {
    std::vector<double> v;
    for (const auto& d : r.seed_results) v.push_back(json_num(jptr(d, k)));
    const double sd = nan_sample_sd(v);
    s += std::string(k[0] == 'm' ? " " : " / ") + fmt(100 * sd, 2);
  }
  return s;
}

}  // namespace

// The top of the page: each main run's headline metrics with their intervals, the gate's verdict
// and the findings' count, so that a reader knows the outcome before the details.
void summary_section(const Manifest& m, Page& page) {
  const auto runs = m.main_runs();
  Table t;
  t.id = "summary";
  t.title = "Summary";
  t.caption =
      "in %, validation split; 95 % intervals over the validation clips (a row of several seeds: their mean, "
      "the seed spread in the benchmark table).";
  // RayPQ only when a run has it (a ground truth with instances): a column of dashes says nothing.
  const bool pq = std::any_of(runs.begin(), runs.end(), [](const Run* r) { return r->result.contains("RayPQ"); });
  t.header = {"Run", "Method", "mIoU", "mIoU 95% CI", "RayIoU", "RayIoU 95% CI", "geometric IoU", "seeds"};
  t.best = {0, 0, 1, 0, 1, 0, 1, 0};
  if (pq) {
    t.header.insert(t.header.begin() + 6, "RayPQ");
    t.best.insert(t.best.begin() + 6, 1);
    t.caption += " RayPQ: the thing classes' objects as panoptic segments along the rays (docs/METRICS.md).";
  }
  auto ci_text = [](const Run& r, const char* k) {
    const auto ci = ci_of(r, k);
    return std::isfinite(ci.first) ? format_percent(ci.first) + " - " + format_percent(ci.second) : std::string();
  };
  for (const Run* r : runs) {
    t.rows.push_back({text_cell(r->name + (r->reference ? " (reference)" : "")), text_cell(r->method),
                      pct_cell(result_metric(*r, "mIoU")), text_cell(ci_text(*r, "mIoU")),
                      pct_cell(result_metric(*r, "RayIoU")), text_cell(ci_text(*r, "RayIoU")),
                      pct_cell(result_metric(*r, "geometric_IoU")),
                      text_cell(std::to_string(r->seed_results.empty() ? 1 : r->seed_results.size()))});
    if (pq) t.rows.back().insert(t.rows.back().begin() + 6, pct_cell(result_metric(*r, "RayPQ")));
  }
  page.body << "<section id=\"summary\"><h2>Summary</h2>\n";
  page.add_table(t);
  std::string lines;
  if (!m.gate.empty()) {
    // Read leniently here: the gate section checks the file and reports what is wrong with it.
    const json g = read_json_file(m.gate, m.path.string() + ": gate");
    if (g.is_object() && g.contains("pass") && g["pass"].is_boolean())
      lines += std::string("<li>Regression gate: <a href=\"#gate\"><b>") + (g["pass"].get<bool>() ? "PASS" : "FAIL") +
               "</b></a></li>\n";
  }
#ifdef HOCC_RENDER_HAS_METRICS
  if (!m.findings.empty())
    lines += "<li><a href=\"#findings\">Findings</a>: " + html_escape(findings_count(check_findings(m))) + "</li>\n";
#endif
  if (!lines.empty()) page.body << "<ul class=\"summary\">\n" << lines << "</ul>\n";
  page.body << "</section>\n";
}

void benchmark_section(const Manifest& m, Page& page) {
  const auto runs = m.main_runs();
  const auto rays = ray_columns(runs);
  const auto cls = class_columns(runs);
  Table t;
  t.id = "main";
  t.title = "Table 1. Benchmark";
  t.caption = "IoU in %, best per column in bold. mIoU over the evaluated classes; RayIoU following SparseOcc.";
  t.header = {"Method", "Run", "Modality", "Frames", "Params (M)", "mIoU"};
  t.best = {0, 0, 0, 0, 0, 1};
  for (const auto& k : rays) t.header.push_back(k), t.best.push_back(1);
  t.header.push_back("mIoU 95% CI");
  t.best.push_back(0);
  bool seeded = false;
  for (const Run* r : runs) seeded |= !r->seed_results.empty();
  if (seeded) {
    t.header.push_back("seeds: sd of mIoU / RayIoU (pp)");
    t.best.push_back(0);
    t.caption += " A row of several seeds shows their mean (its standard deviation over the seeds beside it).";
  }
  std::vector<const Run*> refs;
  for (const Run* r : runs)
    if (r->reference) refs.push_back(r);
  if (!refs.empty()) {
    t.header.push_back("vs references");
    t.best.push_back(0);
    t.caption +=
        " Rows marked reference are non-learned predictors (docs/TRAINING.md); a learned row that does "
        "not beat every reference on mIoU, RayIoU and geometric IoU is flagged: it has not learned what "
        "the table compares.";
  }
  for (const auto& c : cls) t.header.push_back(c), t.best.push_back(1);
  bool pretrained = false;
  for (const Run* r : runs) pretrained |= !r->init_from.empty();
  if (pretrained)
    t.caption +=
        " A run marked \"from pretrain X\" started from the weights of the experiment's pretraining X "
        "(train.init_from; the blocks its config names in init_blocks and freeze).";
  for (const Run* r : runs) {
    const std::string run = r->init_from.empty() ? r->name : r->name + " (from pretrain " + r->init_from + ")";
    std::vector<TableCell> row{text_cell(r->method),   text_cell(run),           text_cell(r->modality),
                               num_cell(r->frames, 0), num_cell(r->params_m, 1), pct_cell(result_metric(*r, "mIoU"))};
    std::string verdict;
    if (!refs.empty()) {
      if (r->reference) {
        verdict = "reference";
      } else {
        std::vector<std::string> below;
        for (const Run* q : refs)
          for (const char* k : {"mIoU", "RayIoU", "geometric_IoU"})
            if (!(result_metric(*r, k) > result_metric(*q, k))) below.push_back(std::string(k) + " of " + q->name);
        verdict = below.empty() ? "above all" : "BELOW: ";
        for (size_t i = 0; i < below.size(); ++i) verdict += (i ? ", " : "") + below[i];
      }
    }
    for (const auto& k : rays) row.push_back(pct_cell(result_metric(*r, k)));
    const auto ci = ci_of(*r, "mIoU");
    row.push_back(
        text_cell(std::isfinite(ci.first) ? format_percent(ci.first) + " - " + format_percent(ci.second) : ""));
    if (seeded) row.push_back(text_cell(seed_spread(*r)));
    if (!refs.empty()) row.push_back(text_cell(verdict));
    for (const auto& c : cls) row.push_back(pct_cell(class_iou(*r, c)));
    t.rows.push_back(row);
  }
  page.body << "<section id=\"benchmark\"><h2>Benchmark</h2>\n";
  page.add_table(t);
#ifdef HOCC_RENDER_HAS_METRICS
  // Differences against the first learned HumanoidOcc row (else the first learned row).
  const Run* ref = nullptr;
  for (const Run* r : runs)
    if (!r->reference && r->method.find("HumanoidOcc") != std::string::npos && !ref) ref = r;
  for (const Run* r : runs)
    if (!r->reference && !ref) ref = r;
  if (ref) differences_table(page, *ref, runs, "main_differences", "Table 1b. Differences against " + ref->name);
#endif
  precision_recall_table(page, runs);
  band_table(page, runs);
  page.body << "</section>\n";
}

// The regression gate's outcome: a PASS / FAIL line a CI reader sees first, then every check.
void gate_section(const Manifest& m, Page& page) {
  if (m.gate.empty()) return;
  const std::string where = m.path.string() + ": gate " + m.gate.string();
  const json g = read_json_file(m.gate, m.path.string() + ": gate");
  if (!g.is_object() || g.value("format", "") != "hocc-gate/1" || !g.contains("checks") || !g["checks"].is_array() ||
      !g.contains("pass") || !g["pass"].is_boolean())
    throw InputError(where + ": expected `hocc gate --out` JSON (\"format\": \"hocc-gate/1\", pass, checks)");
  const bool pass = g["pass"].get<bool>();
  Table t;
  t.id = "gate";
  t.title = "Regression gate";
  t.caption = "result " + g.value("result", std::string("?")) + " against baseline " +
              g.value("baseline", std::string("?")) + ", rules from " + g.value("config", std::string("?")) +
              ". Values in %, delta in percentage points.";
  t.header = {"Metric", "Baseline", "Result", "Delta (pp)", "Rule", "Outcome"};
  t.best.assign(t.header.size(), 0);
  size_t failed = 0;
  for (size_t i = 0; i < g["checks"].size(); ++i) {
    const json& c = g["checks"][i];
    if (!c.is_object() || !c.contains("metric") || !c.contains("pass"))
      throw InputError(where + ": checks[" + std::to_string(i) + "]: needs metric and pass");
    const bool ok = c["pass"].is_boolean() && c["pass"].get<bool>();
    failed += !ok;
    const json* b = jptr(c, "baseline");
    const json* r = jptr(c, "result");
    const json* d = jptr(c, "delta_pp");
    std::string outcome = ok ? "pass" : "FAIL";
    if (c.contains("reason") && c["reason"].is_string()) outcome += ": " + c["reason"].get<std::string>();
    t.rows.push_back({text_cell(c["metric"].is_string() ? c["metric"].get<std::string>() : c["metric"].dump()),
                      pct_cell(json_num(b)), pct_cell(json_num(r)), num_cell(json_num(d), 2),
                      text_cell(c.value("rule", std::string())), text_cell(outcome)});
  }
  page.body << "<section id=\"gate\"><h2>Regression gate</h2>\n<p class=\"" << (pass ? "gate-pass" : "gate-fail")
            << "\"><b>" << (pass ? "PASS" : "FAIL") << "</b>: "
            << (pass ? "every check passed (" + std::to_string(t.rows.size()) + ")"
                     : std::to_string(failed) + " of " + std::to_string(t.rows.size()) + " checks failed")
            << "</p>\n";
  page.add_table(t);
  page.body << "</section>\n";
}

void ablations_section(const Manifest& m, Page& page) {
  if (m.ablations.empty()) return;
  page.body << "<section id=\"ablations\"><h2>Ablations</h2>\n";
  for (size_t ai = 0; ai < m.ablations.size(); ++ai) {
    const Ablation& a = m.ablations[ai];
    std::vector<const Run*> rv;
    for (const auto& n : a.runs)
      for (const auto& r : m.runs)
        if (r.name == n) rv.push_back(&r);
    const auto rays = ray_columns(rv);
    Table t;
    t.id = "ablation_" + a.name;
    t.title = "Ablation: " + a.title;
    t.caption = "IoU in %, best per column in bold; delta against the first row.";
    t.header = {a.variable, "Run", "mIoU", "delta mIoU"};
    t.best = {0, 0, 1, 0};
    for (const auto& k : rays) t.header.push_back(k), t.best.push_back(1);
    const double base = rv.empty() ? kNaN : result_metric(*rv.front(), "mIoU");
    json data = json::array();
    bool numeric = true;
    for (const Run* r : rv) numeric &= variable_value(*r, a.variable).is_number();
    for (size_t i = 0; i < rv.size(); ++i) {
      const Run& r = *rv[i];
      const json var = variable_value(r, a.variable);
      const double mi = result_metric(r, "mIoU");
      std::string delta = "-";
      if (std::isfinite(mi) && std::isfinite(base)) {
        const double d = 100 * (mi - base);
        delta = (d >= 0 ? "+" : "") + fmt(d, 2);
      }
      std::vector<TableCell> row{text_cell(var.is_null() ? "" : setting_text(var)), text_cell(r.name), pct_cell(mi),
                                 text_cell(delta)};
      for (const auto& k : rays) row.push_back(pct_cell(result_metric(r, k)));
      t.rows.push_back(row);
      for (const char* k : {"mIoU", "RayIoU"}) {
        const double v = result_metric(r, k);
        if (!std::isfinite(v)) continue;
        json d = {{"metric", k}, {"value", std::round(v * 1e6) / 1e4}, {"order", i}, {"run", r.name}};
        d["x"] = numeric ? var : json(var.is_null() ? r.name : setting_text(var));
        data.push_back(d);
      }
    }
    page.add_table(t);
#ifdef HOCC_RENDER_HAS_METRICS
    if (!rv.empty())
      differences_table(page, *rv.front(), rv, "ablation_" + a.name + "_differences",
                        "Ablation: " + a.title + ", differences against " + rv.front()->name);
#endif
    if (!data.empty())
      page.add_chart({"ablation_" + std::to_string(ai), "", "Ablation curve: " + a.title + " (mIoU and RayIoU, %).",
                      ablation_spec(a.title, a.variable, numeric, data)});
  }
  page.body << "</section>\n";
}

namespace {

// One row of the fidelity table: a clip's (or all clips') figures of `hocc annotate --fidelity`.
std::vector<TableCell> fidelity_row(const std::string& name, const json& c) {
  const auto at = [&](std::initializer_list<const char*> path) {
    const json* j = &c;
    for (const char* k : path)
      if (!(j = jptr(*j, k))) return kNaN;
    return json_num(j);
  };
  const double frames = at({"frames"});
  return {text_cell(name),
          num_cell(frames, 0),
          pct_cell(at({"all_voxels", "miou"})),
          pct_cell(at({"all_voxels", "geometric_iou"})),
          pct_cell(at({"mask_camera", "miou"})),
          pct_cell(at({"mask_camera", "geometric_iou"})),
          pct_cell(at({"never_observed"})),
          pct_cell(at({"visibility", "mask_camera", "recall"})),
          pct_cell(at({"visibility", "mask_camera", "precision"})),
          pct_cell(at({"visibility", "mask_lidar", "recall"})),
          pct_cell(at({"visibility", "mask_lidar", "precision"}))};
}

}  // namespace

void fidelity_section(const Manifest& m, Page& page) {
  if (m.fidelity.empty()) return;
  const std::string W = m.fidelity.string();
  const json f = read_json_file(m.fidelity, m.path.string() + ": fidelity");
  const json* all = jptr(f, "all");
  if (!all || !all->is_object())
    throw InputError(W + ": all: missing (expected the output of hocc annotate --fidelity, docs/ANNOTATION.md)");
  // The raw file beside the page, for whoever wants every count.
  write_file_atomically(page.out / "provenance" / "fidelity.json", f.dump(1) + "\n");
  const auto setting = [&](const char* k) {
    const json* v = jptr(f, k);
    return v ? setting_text(*v) : std::string("-");
  };
  Table t;
  t.id = "fidelity";
  t.title = "Annotation fidelity";
  t.caption = "the ground truth against the simulator's true surfaces, in %: dataset " + setting("dataset") +
              ", poses " + setting("poses") + ", every " + setting("frame_stride") + "th frame, surfaces sampled at " +
              fmt(json_num(jptr(f, "sample_spacing_m")), 3) +
              " m. Never observed: share of the true occupied voxels that the ground truth leaves free. Mask "
              "recall / precision: each visibility mask against the voxels the true sensor rays observe.";
  t.header = {"Clips",
              "frames",
              "mIoU, all voxels",
              "geometric IoU, all voxels",
              "mIoU, camera mask",
              "geometric IoU, camera mask",
              "never observed",
              "mask_camera recall",
              "mask_camera precision",
              "mask_lidar recall",
              "mask_lidar precision"};
  t.best.assign(t.header.size(), 0);
  t.rows.push_back(fidelity_row("all", *all));
  if (const json* clips = jptr(f, "clips"))
    for (auto it = clips->begin(); it != clips->end(); ++it) t.rows.push_back(fidelity_row(it.key(), *it));
  // Per-class IoU over all clips, folded away: the summary row says whether to look.
  Table pc;
  pc.id = "fidelity_classes";
  pc.title = "Annotation fidelity per class";
  pc.caption = "IoU in % of each class of the ground truth against the true surfaces, all clips.";
  pc.header = {"Class", "IoU, all voxels", "IoU, camera mask"};
  pc.best = {0, 0, 0};
  if (const json* cls = jptr(*all, "all_voxels"); cls && jptr(*cls, "classes")) {
    const json& a = *jptr(*cls, "classes");
    const json* in_mask = jptr(*all, "mask_camera");
    const json* mc = in_mask ? jptr(*in_mask, "classes") : nullptr;
    for (auto it = a.begin(); it != a.end(); ++it) {
      const json* b = mc ? jptr(*mc, it.key()) : nullptr;
      pc.rows.push_back(
          {text_cell(it.key()), pct_cell(json_num(jptr(*it, "iou"))), pct_cell(b ? json_num(jptr(*b, "iou")) : kNaN)});
    }
  }
  page.body << "<section id=\"fidelity\"><h2>Annotation fidelity</h2>\n";
  page.add_table(t);
  if (!pc.rows.empty()) {
    page.body << "<details><summary>per class</summary>\n";
    page.add_table(pc);
    page.body << "</details>\n";
  }
  page.body << "<p class=\"files\">Every count: <a href=\"provenance/fidelity.json\">fidelity.json</a>.</p>\n";
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
