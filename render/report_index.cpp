#include "render/report_index.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/error.h"
#include "render/embedded_assets.h"
#include "render/report.h"
#include "render/report_page.h"
#include "render/report_results.h"
#include "render/report_sections.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace hocc::render {

namespace report {

json runs_json(const Manifest& m, const std::string& data_profile, const std::string& commit) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json runs = json::array();
  for (const Run& r : m.runs) {
    const auto ci = ci_of(r, "mIoU");
    double per_frame = kNaN;
    if (const json* fr = jptr(r.result, "frames"))
      per_frame = json_num(jptr(r.timings, "predict")) / json_num(jptr(*fr, "evaluated"));
    runs.push_back({{"name", r.name},
                    {"method", r.method},
                    {"modality", r.modality},
                    {"frames", num(r.frames)},
                    {"params_m", num(r.params_m)},
                    {"mIoU", num(result_metric(r, "mIoU"))},
                    {"RayIoU", num(result_metric(r, "RayIoU"))},
                    {"RayPQ", num(result_metric(r, "RayPQ"))},
                    {"geometric_IoU", num(result_metric(r, "geometric_IoU"))},
                    {"mIoU_ci95", std::isfinite(ci.first) ? json::array({ci.first, ci.second}) : json(nullptr)},
                    {"predict_s_per_frame", num(per_frame)},
                    {"seeds", r.seed_results.empty() ? size_t(1) : r.seed_results.size()},
                    {"reference", r.reference},
                    {"main", r.in_main}});
  }
  const json* exp = jptr(m.provenance, "profile");
  return {{"format", "hocc-report-runs/1"}, {"title", m.title}, {"experiment", exp ? setting_text(*exp) : ""},
          {"data", data_profile},           {"commit", commit}, {"runs", runs}};
}

}  // namespace report

namespace {

using report::html_escape;

struct Listed {
  fs::path rel;  ///< the report folder, relative to the index's folder
  json runs;
};

// Reads and checks one runs.json; errors name the file and the field.
json read_runs(const fs::path& file) {
  const std::string where = file.string();
  const json j = parse_json(read_file(file), where);
  if (!j.is_object() || j.value("format", "") != "hocc-report-runs/1")
    throw InputError(where + ": format: expected \"hocc-report-runs/1\"");
  if (!j.contains("runs") || !j["runs"].is_array()) throw InputError(where + ": runs: expected a list");
  for (size_t i = 0; i < j["runs"].size(); ++i) {
    const json& r = j["runs"][i];
    const std::string at = where + ": runs[" + std::to_string(i) + "]";
    if (!r.is_object() || !r.contains("name") || !r["name"].is_string()) throw InputError(at + ": name: missing");
    for (const char* k : {"mIoU", "RayIoU", "RayPQ", "geometric_IoU", "params_m", "frames", "predict_s_per_frame"})
      if (r.contains(k) && !r[k].is_null() && !r[k].is_number()) throw InputError(at + ": " + k + ": not a number");
  }
  return j;
}

std::string text_of(const json& j, const char* k) {
  return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : "";
}
double num_of(const json& j, const char* k) { return report::json_num(report::jptr(j, k)); }

}  // namespace

IndexSummary write_report_index(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  IndexSummary s;
  std::vector<Listed> listed;
  std::vector<fs::path> found;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    if (it.depth() >= 4) it.disable_recursion_pending();
    if (it->is_regular_file() && it->path().filename() == "index.html") found.push_back(it->path().parent_path());
  }
  std::sort(found.begin(), found.end());
  for (const fs::path& rep : found) {
    if (!fs::exists(rep / "runs.json")) {
      ++s.without_runs;
      continue;
    }
    listed.push_back({fs::relative(rep, dir), read_runs(rep / "runs.json")});
  }
  if (listed.empty())
    throw InputError(dir.string() + ": no report with runs.json found (up to 4 folders deep; reports written by " +
                     "an older hocc have none: run hocc report again)");
  Table t;
  t.id = "leaderboard";
  t.title = "Leaderboard";
  t.caption =
      "every run of the reports under this folder; IoU in %, validation split as each report says; click "
      "a column to sort.";
  t.header = {"Method", "Run",         "Modality",   "Frames",        "Params (M)",
              "mIoU",   "mIoU 95% CI", "RayIoU",     "geometric IoU", "predict s/frame",
              "seeds",  "data",        "experiment", "commit",        "report"};
  t.best = {0, 0, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 0, 0, 0};
  // RayPQ only when a run has it (a ground truth with instances).
  bool pq = false;
  for (const Listed& l : listed)
    for (const json& r : l.runs["runs"]) pq = pq || std::isfinite(num_of(r, "RayPQ"));
  if (pq) t.header.insert(t.header.begin() + 8, "RayPQ"), t.best.insert(t.best.begin() + 8, 1);
  for (const Listed& l : listed) {
    ++s.reports;
    for (const json& r : l.runs["runs"]) {
      ++s.runs;
      std::string ci;
      if (r.contains("mIoU_ci95") && r["mIoU_ci95"].is_array() && r["mIoU_ci95"].size() == 2)
        ci = format_percent(report::json_num(&r["mIoU_ci95"][0])) + " - " +
             format_percent(report::json_num(&r["mIoU_ci95"][1]));
      const std::string commit = text_of(l.runs, "commit");
      t.rows.push_back({report::text_cell(text_of(r, "method")),
                        report::text_cell(text_of(r, "name") + (r.value("reference", false) ? " (reference)" : "")),
                        report::text_cell(text_of(r, "modality")), report::num_cell(num_of(r, "frames"), 0),
                        report::num_cell(num_of(r, "params_m"), 2), report::pct_cell(num_of(r, "mIoU")),
                        report::text_cell(ci), report::pct_cell(num_of(r, "RayIoU")),
                        report::pct_cell(num_of(r, "geometric_IoU")),
                        report::num_cell(num_of(r, "predict_s_per_frame"), 3), report::num_cell(num_of(r, "seeds"), 0),
                        report::text_cell(text_of(l.runs, "data")), report::text_cell(text_of(l.runs, "experiment")),
                        report::text_cell(commit.substr(0, 10)), report::text_cell((l.rel / "index.html").string())});
      if (pq) t.rows.back().insert(t.rows.back().begin() + 8, report::pct_cell(num_of(r, "RayPQ")));
    }
  }
  t.files_dir = "";  // the Markdown and CSV sit beside the page, not under tables/ as in a report
  t.mark_best();
  const std::string table = t.html();
  std::vector<std::string> profiles;
  for (const Listed& l : listed) profiles.push_back(text_of(l.runs, "data"));
  std::sort(profiles.begin(), profiles.end());
  profiles.erase(std::unique(profiles.begin(), profiles.end()), profiles.end());
  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>hocc leaderboard</title>\n"
      "<style>\n" +
      std::string(embedded::report_css()) + "th{cursor:pointer}</style>\n</head><body>\n<h1>Leaderboard</h1>\n<p>" +
      std::to_string(s.runs) + " runs of " + std::to_string(s.reports) +
      " reports under this folder (hocc report --index).</p>\n"
      "<p><label>data profile <select id=\"profile\"><option value=\"*\">all</option>";
  for (const std::string& p : profiles)
    page += "<option value=\"" + html_escape(p) + "\">" + html_escape(p.empty() ? "(none)" : p) + "</option>";
  page += "</select></label></p>\n" + table + "<script>\n" + std::string(embedded::leaderboard_js()) +
          "</script>\n</body></html>\n";
  s.page = dir / "leaderboard.html";
  write_file_atomically(dir / "leaderboard.md", t.markdown());
  write_file_atomically(dir / "leaderboard.csv", t.csv());
  write_file_atomically(s.page, page);
  return s;
}

}  // namespace hocc::render
