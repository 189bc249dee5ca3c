// The report's provenance section: where the numbers come from (commit, seeds, machines, runs,
// stage timings) and the configurations, copied beside the page.
#include <sys/utsname.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/config_base.h"
#include "core/error.h"
#include "render/report_page.h"
#include "render/report_results.h"
#include "render/report_sections.h"

#ifndef HOCC_SOURCE_DIR
#define HOCC_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render::report {

namespace {

// A shell command's output without its trailing line ends; empty when it cannot run.
std::string run_cmd(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof(buf), p)) out += buf;
    ::pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

// The computer writing the report: OS, cores, CPU model and memory.
std::string machine_here() {
  std::string cpu;
  std::ifstream ci("/proc/cpuinfo");
  for (std::string l; std::getline(ci, l);)
    if (l.rfind("model name", 0) == 0) {
      cpu = l.substr(l.find(':') + 2);
      break;
    }
  std::string mem;
  std::ifstream mi("/proc/meminfo");
  for (std::string l; std::getline(mi, l);)
    if (l.rfind("MemTotal:", 0) == 0) {
      std::istringstream s(l.substr(9));
      double kb = 0;
      s >> kb;
      mem = fmt(kb / 1048576.0, 1) + " GiB";
      break;
    }
  utsname u{};
  ::uname(&u);
  return std::string(u.sysname) + " " + u.release + " " + u.machine + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " cores" + (cpu.empty() ? "" : " (" + cpu + ")") +
         (mem.empty() ? "" : ", " + mem);
}

}  // namespace

std::string report_commit(const Manifest& m, bool* from_manifest) {
  const json* v = jptr(m.provenance, "git_commit");
  std::string commit = v ? setting_text(*v) : "";
  if (from_manifest) *from_manifest = !commit.empty();
  if (commit.empty()) commit = run_cmd("git -C '" + std::string(HOCC_SOURCE_DIR) + "' rev-parse HEAD 2>/dev/null");
  return commit;
}

void provenance_section(const Manifest& m, Page& page, const std::string& commit, bool commit_from_manifest) {
  const json& p = m.provenance;
  Table t;
  t.id = "provenance";
  t.title = "Provenance";
  t.header = {"Item", "Value"};
  t.best = {0, 0};
  auto pstr = [&](const char* k) -> std::string {
    const json* v = jptr(p, k);
    return v ? setting_text(*v) : "";
  };
  const std::string commit_note =
      commit_from_manifest ? "from the manifest" : "of the source tree that wrote the report";
  t.rows.push_back(
      {text_cell("git commit"), text_cell(commit.empty() ? "unknown" : commit + " (" + commit_note + ")")});
  for (const char* k : {"seed", "command", "date", "profile"})
    if (!pstr(k).empty()) t.rows.push_back({text_cell(k), text_cell(pstr(k))});
  if (!pstr("machine").empty()) t.rows.push_back({text_cell("machine (experiments)"), text_cell(pstr("machine"))});
  t.rows.push_back({text_cell("machine (report)"), text_cell(machine_here())});
  t.rows.push_back({text_cell("manifest"), text_cell(m.path.filename().string() + " (copied to provenance/)")});
  for (const auto& r : m.runs) {
    std::string s = "result " + r.result_path.filename().string();
    if (!r.seed.empty()) s += ", seed " + r.seed;
    if (const json* pre = jptr(r.result, "preset")) s += ", metric preset " + setting_text(*pre);
    if (const json* fr = jptr(r.result, "frames"))
      if (const json* ev = jptr(*fr, "evaluated")) s += ", " + setting_text(*ev) + " frames evaluated";
    if (!r.settings.empty()) s += ", settings " + r.settings.dump();
    t.rows.push_back({text_cell("run " + r.name), text_cell(s)});
  }
  page.body << "<section id=\"provenance\"><h2>Provenance</h2>\n";
  page.add_table(t);
  // Stage timings: the manifest's global stages and each run's.
  std::vector<std::string> stages;
  auto add_stages = [&](const json& tj) {
    for (auto it = tj.begin(); it != tj.end(); ++it)
      if (std::find(stages.begin(), stages.end(), it.key()) == stages.end()) stages.push_back(it.key());
  };
  const json* gt = jptr(p, "timings_s");
  if (gt && gt->is_object()) add_stages(*gt);
  for (const auto& r : m.runs) add_stages(r.timings);
  if (!stages.empty()) {
    Table tt;
    tt.id = "timings";
    tt.title = "Stage timings";
    tt.caption = "seconds of wall-clock time.";
    tt.header = {"Scope"};
    tt.best = {0};
    for (const auto& s : stages) tt.header.push_back(s), tt.best.push_back(0);
    auto row_of = [&](const std::string& scope, const json& tj) {
      std::vector<TableCell> row{text_cell(scope)};
      for (const auto& s : stages) row.push_back(num_cell(json_num(jptr(tj, s)), 1));
      tt.rows.push_back(row);
    };
    if (gt && gt->is_object()) row_of("experiment", *gt);
    for (const auto& r : m.runs)
      if (!r.timings.empty()) row_of(r.name, r.timings);
    page.add_table(tt);
  }
  // Configs: the files named by the manifest and each result's metric configuration, verbatim.
  fs::create_directories(page.out / "provenance");
  write_file_atomically(page.out / "provenance" / "manifest.json", read_file(m.path));
  page.body << "<h3>Configurations</h3>\n";
  std::vector<fs::path> cfgs;
  if (const json* c = jptr(p, "configs")) {
    if (!c->is_array()) throw InputError(m.path.string() + ": provenance.configs must be a list of paths");
    for (const auto& e : *c) {
      if (!e.is_string()) throw InputError(m.path.string() + ": provenance.configs: expected paths");
      cfgs.push_back(m.resolve(e.get<std::string>()));
    }
  }
  for (const auto& r : m.runs)
    if (!r.config_path.empty()) cfgs.push_back(r.config_path);
  std::set<std::string> done;
  for (const auto& c : cfgs) {
    if (!done.insert(c.string()).second) continue;
    if (!fs::exists(c)) throw InputError(m.path.string() + ": config " + c.string() + ": file missing");
    const std::string text = resolve_config_text(c);  // bases merged: the page shows what ran
    const std::string name = std::to_string(done.size()) + "_" + c.filename().string();
    write_file_atomically(page.out / "provenance" / name, text);
    page.body << "<details><summary>" << html_escape(c.string()) << " (<a href=\"provenance/" << html_escape(name)
              << "\">file</a>)</summary><pre>" << html_escape(text) << "</pre></details>\n";
  }
  for (const auto& r : m.runs)
    if (const json* c = jptr(r.result, "config"))
      page.body << "<details><summary>metric configuration of run " << html_escape(r.name) << "</summary><pre>"
                << html_escape(c->dump(2)) << "</pre></details>\n";
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
