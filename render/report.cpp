#include "render/report.h"

#include <sys/utsname.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/classset.h"
#include "core/error.h"
#include "core/grid.h"
#include "core/occupancy.h"
#include "render/animation.h"
#include "render/panels.h"
#include "render/voxel_renderer.h"
#ifdef HOCC_RENDER_HAS_DATA
#include "data/dataset.h"
#include "render/dataset_views.h"
#endif

#ifndef HOCC_SOURCE_DIR
#define HOCC_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string md_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", decimals, v);
  return b;
}

}  // namespace

std::string format_percent(double f) { return std::isfinite(f) ? fmt(100.0 * f, 2) : "-"; }

// ---------------------------------------------------------------- tables

void Table::mark_best() {
  for (size_t c = 0; c < header.size() && c < best.size(); ++c) {
    if (best[c] == 0) continue;
    double b = kNaN;
    for (const auto& r : rows)
      if (c < r.size() && std::isfinite(r[c].value))
        b = std::isnan(b) ? r[c].value : (best[c] > 0 ? std::max(b, r[c].value) : std::min(b, r[c].value));
    if (std::isnan(b) || rows.size() < 2) continue;
    for (auto& r : rows)
      if (c < r.size()) r[c].best = std::isfinite(r[c].value) && r[c].value == b;
  }
}

std::string Table::markdown() const {
  std::ostringstream o;
  o << "**" << md_escape(title) << "**";
  if (!caption.empty()) o << " " << md_escape(caption);
  o << "\n\n|";
  for (const auto& h : header) o << " " << md_escape(h) << " |";
  o << "\n|";
  for (size_t c = 0; c < header.size(); ++c) o << (c == 0 ? " --- |" : " ---: |");
  o << "\n";
  for (const auto& r : rows) {
    o << "|";
    for (const auto& cell : r) o << " " << (cell.best ? "**" + md_escape(cell.text) + "**" : md_escape(cell.text)) << " |";
    o << "\n";
  }
  return o.str();
}

std::string Table::csv() const {
  std::ostringstream o;
  for (size_t c = 0; c < header.size(); ++c) o << (c ? "," : "") << csv_field(header[c]);
  o << "\r\n";
  for (const auto& r : rows) {
    for (size_t c = 0; c < r.size(); ++c) o << (c ? "," : "") << csv_field(r[c].text == "-" ? "" : r[c].text);
    o << "\r\n";
  }
  return o.str();
}

std::string Table::html() const {
  std::ostringstream o;
  o << "<figure class=\"table\"><figcaption><b>" << html_escape(title) << "</b>";
  if (!caption.empty()) o << " " << html_escape(caption);
  o << " <span class=\"files\">(<a href=\"tables/" << id << ".md\">Markdown</a>, <a href=\"tables/" << id
    << ".csv\">CSV</a>)</span></figcaption>\n<table id=\"table-" << html_escape(id) << "\"><thead><tr>";
  for (const auto& h : header) o << "<th>" << html_escape(h) << "</th>";
  o << "</tr></thead><tbody>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (size_t c = 0; c < r.size(); ++c) {
      const bool num = std::isfinite(r[c].value);
      o << "<td" << (r[c].best ? " class=\"best num\"" : num ? " class=\"num\"" : "") << ">" << html_escape(r[c].text)
        << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</tbody></table></figure>\n";
  return o.str();
}

fs::path report_asset_dir() {
  if (const char* d = std::getenv("HOCC_RENDER_ASSETS")) return d;
  return fs::path(HOCC_SOURCE_DIR) / "render" / "assets";
}

// ---------------------------------------------------------------- manifest

namespace {

json read_json_file(const fs::path& p, const std::string& what) {
  if (!fs::exists(p)) throw InputError(what + ": " + p.string() + ": file missing");
  const std::string text = read_file(p);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(what + ": " + p.string() + ": invalid JSON: " + e.what());
  }
}

// Strict reading of the manifest (our own format): unknown keys and wrong types are errors.
struct Obj {
  const json& j;
  std::string where;
  std::set<std::string> used;
  Obj(const json& jj, std::string w) : j(jj), where(std::move(w)) {
    if (!j.is_object()) throw InputError(where + ": expected a JSON object");
  }
  bool has(const std::string& k) { return j.contains(k) && !j.at(k).is_null(); }
  const json& get(const std::string& k) {
    used.insert(k);
    if (!j.contains(k)) throw InputError(where + ": missing field '" + k + "'");
    return j.at(k);
  }
  std::string str(const std::string& k, const std::optional<std::string>& dflt = std::nullopt) {
    used.insert(k);
    if (!has(k)) {
      if (dflt) return *dflt;
      throw InputError(where + ": missing field '" + k + "'");
    }
    const json& v = j.at(k);
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number()) return v.dump();
    throw InputError(where + ": field '" + k + "' must be a string");
  }
  double num(const std::string& k, double dflt) {
    used.insert(k);
    if (!has(k)) return dflt;
    const json& v = j.at(k);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw InputError(where + ": field '" + k + "' must be a finite number");
    return v.get<double>();
  }
  const json* opt(const std::string& k) {
    used.insert(k);
    return has(k) ? &j.at(k) : nullptr;
  }
  void finish() const {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!used.count(it.key())) throw InputError(where + ": unknown field '" + it.key() + "'");
  }
};

struct Run {
  std::string name, method, modality, where;
  double frames = kNaN, params_m = kNaN;
  bool in_main = true;
  json settings = json::object();
  json timings = json::object();
  json result;
  fs::path result_path, config_path, loss_log, val_log, predictions;
  std::string seed;
  bool reference = false;  ///< a non-learned reference predictor (prior, lidar_sweep)
};

struct Ablation {
  std::string name, title, variable;
  std::vector<std::string> runs;
};

struct GalleryItem {
  std::string title;
  std::string clip, frame;  // dataset frame
  fs::path gt, pred;        // bare files
};

struct Manifest {
  fs::path path, dir;
  std::string title = "hocc report", description, classes = "home";
  std::vector<Run> runs;
  std::vector<Ablation> ablations;
  fs::path dataset;
  std::string split = "all";
  int dataset_max_frames = 200;
  fs::path fidelity;
  fs::path gate;  // `hocc gate --out` JSON (hocc-gate/1)
  std::string gallery_run, gallery_view = "chase";
  int gallery_max = 3;
  bool gallery_animate = true;
  std::vector<GalleryItem> gallery;
  bool has_gallery = false;
  json provenance = json::object();
};

fs::path resolve(const Manifest& m, const std::string& p) {
  const fs::path q(p);
  return q.is_absolute() ? q : m.dir / q;
}

double json_num(const json* j) {
  if (!j || !j->is_number()) return kNaN;
  return j->get<double>();
}

const json* jptr(const json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

Manifest read_manifest(const fs::path& path) {
  Manifest m;
  m.path = path;
  m.dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const std::string W = path.string();
  const json root = read_json_file(path, "manifest");
  Obj o(root, W);
  if (o.has("format")) {
    const std::string f = o.str("format");
    if (f != "hocc-report-manifest/1")
      throw InputError(W + ": format '" + f + "' is not hocc-report-manifest/1");
  } else {
    o.used.insert("format");
  }
  m.title = o.str("title", m.title);
  m.description = o.str("description", "");
  m.classes = o.str("classes", m.classes);
  const json& runs = o.get("runs");
  if (!runs.is_array() || runs.empty()) throw InputError(W + ": 'runs' must be a non-empty list");
  std::set<std::string> names;
  for (size_t i = 0; i < runs.size(); ++i) {
    Run r;
    r.where = W + ": runs[" + std::to_string(i) + "]";
    Obj ro(runs[i], r.where);
    r.name = ro.str("name");
    r.where += " (" + r.name + ")";
    ro.where = r.where;
    if (!names.insert(r.name).second) throw InputError(r.where + ": duplicate run name");
    r.method = ro.str("method", r.name);
    r.modality = ro.str("modality", "");
    r.frames = ro.num("frames", kNaN);
    r.params_m = ro.num("params_m", kNaN);
    if (const json* v = ro.opt("main")) {
      if (!v->is_boolean()) throw InputError(r.where + ": field 'main' must be true or false");
      r.in_main = v->get<bool>();
    }
    if (const json* v = ro.opt("settings")) {
      if (!v->is_object()) throw InputError(r.where + ": field 'settings' must be an object");
      r.settings = *v;
    }
    if (const json* v = ro.opt("timings_s")) {
      if (!v->is_object()) throw InputError(r.where + ": field 'timings_s' must be an object of seconds");
      for (auto it = v->begin(); it != v->end(); ++it)
        if (!it->is_number()) throw InputError(r.where + ": timings_s." + it.key() + " must be a number of seconds");
      r.timings = *v;
    }
    r.seed = ro.has("seed") ? ro.str("seed") : (ro.used.insert("seed"), std::string());
    r.result_path = resolve(m, ro.str("result"));
    if (ro.has("config")) r.config_path = resolve(m, ro.str("config"));
    else ro.used.insert("config");
    if (ro.has("loss_log")) r.loss_log = resolve(m, ro.str("loss_log"));
    else ro.used.insert("loss_log");
    if (ro.has("val_log")) r.val_log = resolve(m, ro.str("val_log"));
    else ro.used.insert("val_log");
    if (const json* ref = ro.opt("reference")) {
      if (!ref->is_boolean()) throw InputError(r.where + ": reference must be true or false");
      r.reference = ref->get<bool>();
    }
    if (ro.has("predictions")) r.predictions = resolve(m, ro.str("predictions"));
    else ro.used.insert("predictions");
    ro.finish();
    r.result = read_json_file(r.result_path, r.where + ": result");
    if (!r.result.is_object()) throw InputError(r.where + ": result " + r.result_path.string() + ": not a JSON object");
    bool any = false;
    for (auto it = r.result.begin(); it != r.result.end(); ++it)
      if ((it.key() == "mIoU" || it.key().rfind("RayIoU", 0) == 0) && (it->is_number() || it->is_null())) any = true;
    if (!any)
      throw InputError(r.where + ": result " + r.result_path.string() +
                       ": has neither mIoU nor RayIoU (is it a `hocc eval` RESULT.json?)");
    for (const char* k : {"mIoU", "RayIoU"})
      if (r.result.contains(k) && !r.result[k].is_number() && !r.result[k].is_null())
        throw InputError(r.where + ": result " + r.result_path.string() + ": field '" + k + "' must be a number or null");
    if (r.result.contains("IoU") && !r.result["IoU"].is_object())
      throw InputError(r.where + ": result " + r.result_path.string() + ": field 'IoU' must map class names to values");
    if (!r.config_path.empty() && !fs::exists(r.config_path))
      throw InputError(r.where + ": config " + r.config_path.string() + ": file missing");
    if (!r.loss_log.empty() && !fs::exists(r.loss_log))
      throw InputError(r.where + ": loss_log " + r.loss_log.string() + ": file missing");
    if (!r.val_log.empty() && !fs::exists(r.val_log))
      throw InputError(r.where + ": val_log " + r.val_log.string() + ": file missing");
    m.runs.push_back(std::move(r));
  }
  if (const json* abl = o.opt("ablations")) {
    if (!abl->is_array()) throw InputError(W + ": 'ablations' must be a list");
    for (size_t i = 0; i < abl->size(); ++i) {
      Ablation a;
      Obj ao((*abl)[i], W + ": ablations[" + std::to_string(i) + "]");
      a.name = ao.str("name");
      a.title = ao.str("title", a.name);
      a.variable = ao.str("variable");
      const json& rl = ao.get("runs");
      if (!rl.is_array() || rl.empty()) throw InputError(ao.where + ": 'runs' must be a non-empty list of run names");
      for (const auto& n : rl) {
        if (!n.is_string() || !names.count(n.get<std::string>()))
          throw InputError(ao.where + ": runs: '" + (n.is_string() ? n.get<std::string>() : n.dump()) +
                           "' is not the name of a run");
        a.runs.push_back(n.get<std::string>());
      }
      ao.finish();
      m.ablations.push_back(a);
    }
  }
  if (const json* d = o.opt("dataset")) {
    Obj dobj(*d, W + ": dataset");
    m.dataset = resolve(m, dobj.str("path"));
    m.split = dobj.str("split", "all");
    m.dataset_max_frames = int(dobj.num("max_frames", 200));
    dobj.finish();
  }
  if (o.has("fidelity")) m.fidelity = resolve(m, o.str("fidelity"));
  else o.used.insert("fidelity");
  if (o.has("gate")) m.gate = resolve(m, o.str("gate"));
  else o.used.insert("gate");
  if (const json* g = o.opt("gallery")) {
    m.has_gallery = true;
    Obj go(*g, W + ": gallery");
    m.gallery_run = go.str("run", "");
    if (!m.gallery_run.empty() && !names.count(m.gallery_run))
      throw InputError(go.where + ": run '" + m.gallery_run + "' is not the name of a run");
    m.gallery_view = go.str("view", m.gallery_view);
    m.gallery_max = int(go.num("max_frames", 3));
    if (const json* a = go.opt("animate")) m.gallery_animate = a->is_boolean() && a->get<bool>();
    if (const json* items = go.opt("frames")) {
      if (!items->is_array()) throw InputError(go.where + ": 'frames' must be a list");
      for (size_t i = 0; i < items->size(); ++i) {
        Obj io((*items)[i], go.where + ".frames[" + std::to_string(i) + "]");
        GalleryItem it;
        it.title = io.str("title", "");
        if (io.has("gt")) {
          it.gt = resolve(m, io.str("gt"));
          if (io.has("pred")) it.pred = resolve(m, io.str("pred"));
          else io.used.insert("pred");
          if (it.title.empty()) it.title = it.gt.parent_path().filename().string() + "/" + it.gt.stem().string();
        } else {
          io.used.insert("gt");
          io.used.insert("pred");
          it.clip = io.str("clip");
          it.frame = io.str("frame");
          if (it.title.empty()) it.title = it.clip + "/" + it.frame;
        }
        io.finish();
        m.gallery.push_back(it);
      }
    }
    go.finish();
  }
  if (const json* p = o.opt("provenance")) {
    if (!p->is_object()) throw InputError(W + ": 'provenance' must be an object");
    m.provenance = *p;
  }
  o.finish();
  if (!m.fidelity.empty() && !fs::exists(m.fidelity))
    throw InputError(W + ": fidelity " + m.fidelity.string() + ": file missing");
  if (!m.gate.empty() && !fs::exists(m.gate)) throw InputError(W + ": gate " + m.gate.string() + ": file missing");
  return m;
}

// ---------------------------------------------------------------- reading results

// Evaluated class names of a result, in id order: config.classes.names[evaluated], else the keys of IoU.
std::vector<std::string> class_columns(const std::vector<Run>& runs) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& r : runs) {
    std::vector<std::string> cls;
    const json* cfg = jptr(r.result, "config");
    const json* cl = cfg ? jptr(*cfg, "classes") : nullptr;
    const json* names = cl ? jptr(*cl, "names") : nullptr;
    const json* ev = cl ? jptr(*cl, "evaluated") : nullptr;
    if (names && ev && names->is_array() && ev->is_array()) {
      for (const auto& id : *ev)
        if (id.is_number_integer() && id.get<int>() >= 0 && id.get<size_t>() < names->size() &&
            (*names)[id.get<size_t>()].is_string())
          cls.push_back((*names)[id.get<size_t>()].get<std::string>());
    } else if (const json* iou = jptr(r.result, "IoU")) {
      const json* fid = cl ? jptr(*cl, "free_id") : nullptr;
      std::string free_name = "free";
      if (fid && names && fid->is_number_integer() && fid->get<size_t>() < names->size())
        free_name = (*names)[fid->get<size_t>()].get<std::string>();
      for (auto it = iou->begin(); it != iou->end(); ++it)
        if (it.key() != free_name) cls.push_back(it.key());
    }
    for (const auto& c : cls)
      if (seen.insert(c).second) out.push_back(c);
  }
  return out;
}

// "RayIoU", "RayIoU@1", "RayIoU-fine@0.25" ... present in any result, in a stable order.
std::vector<std::string> ray_columns(const std::vector<Run>& runs) {
  std::map<std::string, std::vector<std::pair<double, std::string>>> by_variant;
  static const std::regex re(R"(^(RayIoU[A-Za-z0-9_\-]*)(@([0-9.]+))?$)");
  for (const auto& r : runs)
    for (auto it = r.result.begin(); it != r.result.end(); ++it) {
      std::smatch mt;
      const std::string k = it.key();
      if (!(it->is_number() || it->is_null()) || !std::regex_match(k, mt, re)) continue;
      const double t = mt[3].matched ? std::stod(mt[3].str()) : -1.0;
      auto& v = by_variant[mt[1].str()];
      if (std::find_if(v.begin(), v.end(), [&](const auto& p) { return p.second == k; }) == v.end())
        v.emplace_back(t, k);
    }
  std::vector<std::string> out;
  // The plain SparseOcc RayIoU first, then other variants.
  std::vector<std::string> variants;
  for (const auto& [name, v] : by_variant) variants.push_back(name);
  std::stable_sort(variants.begin(), variants.end(), [](const std::string& a, const std::string& b) {
    return (a == "RayIoU") > (b == "RayIoU");
  });
  for (const auto& name : variants) {
    auto v = by_variant[name];
    std::sort(v.begin(), v.end());
    for (const auto& p : v) out.push_back(p.second);
  }
  return out;
}

double result_metric(const Run& r, const std::string& key) { return json_num(jptr(r.result, key)); }

double class_iou(const Run& r, const std::string& cls) {
  const json* iou = jptr(r.result, "IoU");
  return iou ? json_num(jptr(*iou, cls)) : kNaN;
}

std::pair<double, double> ci_of(const Run& r, const std::string& metric) {
  const json* ci = jptr(r.result, "ci95");
  const json* v = ci ? jptr(*ci, metric) : nullptr;
  if (!v || !v->is_array() || v->size() != 2) return {kNaN, kNaN};
  return {json_num(&(*v)[0]), json_num(&(*v)[1])};
}

TableCell text_cell(const std::string& s) { return {s.empty() ? "-" : s, kNaN, false}; }
TableCell pct_cell(double f) { return {format_percent(f), std::isfinite(f) ? 100.0 * f : kNaN, false}; }
TableCell num_cell(double v, int dec) { return {fmt(v, dec), std::isfinite(v) ? v : kNaN, false}; }

std::string setting_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    std::ostringstream o;
    o << v.get<double>();
    return o.str();
  }
  return v.dump();
}

// Value of an ablation variable for a run: frames, params_m, modality, method or a settings key.
json variable_value(const Run& r, const std::string& var) {
  if (var == "frames") return std::isfinite(r.frames) ? json(r.frames) : json(nullptr);
  if (var == "params_m") return std::isfinite(r.params_m) ? json(r.params_m) : json(nullptr);
  if (var == "modality") return r.modality;
  if (var == "method") return r.method;
  const std::string key = var.rfind("settings.", 0) == 0 ? var.substr(9) : var;
  const json* v = jptr(r.settings, key);
  return v ? *v : json(nullptr);
}

// ---------------------------------------------------------------- charts

struct Chart {
  std::string id, title, caption;
  json spec;
};

json vl_base(const std::string& title) {
  return {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
          {"title", title},
          {"background", "white"},
          {"config", {{"font", "sans-serif"}, {"view", {{"stroke", "#ddd"}}}}}};
}


}  // namespace

// ---------------------------------------------------------------- the report

namespace {

struct Builder {
  Manifest m;
  fs::path out;
  ReportOptions opt;
  std::vector<Table> tables;
  std::vector<Chart> charts;
  std::ostringstream body;
  size_t images = 0;

  Table& add_table(Table t) {
    t.mark_best();
    tables.push_back(std::move(t));
    return tables.back();
  }
  void emit_table(const Table& t) { body << t.html(); }
  void emit_chart(const Chart& c) {
    charts.push_back(c);
    body << "<figure class=\"chart-box\"><div class=\"chart\" id=\"chart-" << html_escape(c.id) << "\"></div>";
    if (!c.caption.empty()) body << "<figcaption>" << html_escape(c.caption) << "</figcaption>";
    body << "</figure>\n";
  }

  std::vector<const Run*> main_runs() const {
    std::vector<const Run*> v;
    for (const auto& r : m.runs)
      if (r.in_main) v.push_back(&r);
    if (v.empty())
      for (const auto& r : m.runs) v.push_back(&r);
    return v;
  }

  void main_table() {
    const auto runs = main_runs();
    std::vector<Run> rv;
    for (auto* r : runs) rv.push_back(*r);
    const auto rays = ray_columns(rv);
    const auto cls = class_columns(rv);
    Table t;
    t.id = "main";
    t.title = "Table 1. Benchmark";
    t.caption = "IoU in %, best per column in bold. mIoU over the evaluated classes; RayIoU following SparseOcc.";
    t.header = {"Method", "Run", "Modality", "Frames", "Params (M)", "mIoU"};
    t.best = {0, 0, 0, 0, 0, 1};
    for (const auto& k : rays) t.header.push_back(k), t.best.push_back(1);
    t.header.push_back("mIoU 95% CI");
    t.best.push_back(0);
    std::vector<const Run*> refs;
    for (const Run* r : runs)
      if (r->reference) refs.push_back(r);
    if (!refs.empty()) {
      t.header.push_back("vs references");
      t.best.push_back(0);
      t.caption += " Rows marked reference are non-learned predictors (docs/TRAINING.md); a learned row that does "
                   "not beat every reference on mIoU, RayIoU and geometric IoU is flagged: it has not learned what "
                   "the table compares.";
    }
    for (const auto& c : cls) t.header.push_back(c), t.best.push_back(1);
    for (const Run* r : runs) {
      std::vector<TableCell> row{text_cell(r->method), text_cell(r->name), text_cell(r->modality),
                                 num_cell(r->frames, 0), num_cell(r->params_m, 1),
                                 pct_cell(result_metric(*r, "mIoU"))};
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
      row.push_back(text_cell(std::isfinite(ci.first) ? format_percent(ci.first) + " - " + format_percent(ci.second)
                                                      : ""));
      if (!refs.empty()) row.push_back(text_cell(verdict));
      for (const auto& c : cls) row.push_back(pct_cell(class_iou(*r, c)));
      t.rows.push_back(row);
    }
    body << "<section id=\"benchmark\"><h2>Benchmark</h2>\n";
    emit_table(add_table(t));
    precision_recall_table(runs);
    band_table(runs);
    body << "</section>\n";
  }

  void precision_recall_table(const std::vector<const Run*>& runs) {
    bool any = false;
    for (auto* r : runs) any |= jptr(r->result, "precision") != nullptr;
    if (!any) return;
    std::vector<Run> rv;
    for (auto* r : runs) rv.push_back(*r);
    const auto cls = class_columns(rv);
    Table t;
    t.id = "precision_recall";
    t.title = "Per-class precision / recall";
    t.caption = "in %, voxel level under the result's mask policy; geometric IoU = occupied vs free.";
    t.header = {"Run", "geometric IoU"};
    t.best = {0, 1};
    for (const auto& c : cls) t.header.push_back(c + " P"), t.header.push_back(c + " R"), t.best.push_back(1),
        t.best.push_back(1);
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
    emit_table(add_table(t));
  }

  void band_table(const std::vector<const Run*>& runs) {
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
            data.push_back({{"run", r->name}, {"band", bands[i]}, {"order", i}, {"metric", metric},
                            {"value", std::round(v * 1e6) / 1e4}});
        }
      t.rows.push_back(row);
    }
    emit_table(add_table(t));
    if (!data.empty()) {
      json s = vl_base("Metric per distance band");
      s["data"] = {{"values", data}};
      s["facet"] = {{"column", {{"field", "metric"}, {"type", "nominal"}, {"title", nullptr}, {"sort", {"mIoU", "RayIoU"}}}}};
      s["spec"] = {{"width", 300},
                   {"height", 220},
                   {"layer",
                    {{{"mark", {{"type", "line"}, {"point", true}}},
                      {"encoding",
                       {{"x", {{"field", "band"}, {"type", "ordinal"}, {"sort", {{"field", "order"}}}, {"title", "distance band"}}},
                        {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}}},
                        {"color", {{"field", "run"}, {"type", "nominal"}}}}}}}}};
      emit_chart({"bands", "", "Metric per distance band (% ; one line per run).", s});
    }
  }

  void charts_section() {
    const auto runs = main_runs();
    body << "<section id=\"charts\"><h2>Charts</h2>\n";
    // The report's comparison figure: metric against model size.
    json pts = json::array();
    for (const Run* r : runs)
      if (std::isfinite(r->params_m))
        for (const char* k : {"mIoU", "RayIoU"}) {
          const double v = result_metric(*r, k);
          if (std::isfinite(v))
            pts.push_back({{"run", r->name}, {"method", r->method}, {"modality", r->modality.empty() ? "-" : r->modality},
                           {"params_m", r->params_m}, {"metric", k}, {"value", std::round(v * 1e6) / 1e4}});
        }
    if (!pts.empty()) {
      json s = vl_base("mIoU and RayIoU against parameters");
      s["data"] = {{"values", pts}};
      s["facet"] = {{"column", {{"field", "metric"}, {"type", "nominal"}, {"title", nullptr}, {"sort", {"mIoU", "RayIoU"}}}}};
      s["resolve"] = {{"scale", {{"y", "independent"}}}};
      s["spec"] = {
          {"width", 320},
          {"height", 240},
          {"layer",
           {{{"mark", {{"type", "point"}, {"filled", true}, {"size", 90}}},
             {"encoding",
              {{"x", {{"field", "params_m"}, {"type", "quantitative"}, {"title", "parameters (M)"}, {"scale", {{"zero", false}}}}},
               {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}, {"scale", {{"zero", false}}}}},
               {"color", {{"field", "modality"}, {"type", "nominal"}}},
               {"tooltip", {{{"field", "run"}}, {{"field", "value"}}}}}}},
            {{"mark", {{"type", "text"}, {"dy", -10}, {"fontSize", 11}}},
             {"encoding",
              {{"x", {{"field", "params_m"}, {"type", "quantitative"}}},
               {"y", {{"field", "value"}, {"type", "quantitative"}}},
               {"text", {{"field", "method"}}}}}}}}};
      emit_chart({"params", "", "The comparison figure: each method's mIoU and RayIoU (%) against its size.", s});
    }
    // Per-class IoU bars.
    std::vector<Run> rv;
    for (auto* r : runs) rv.push_back(*r);
    const auto cls = class_columns(rv);
    json bars = json::array();
    for (const Run* r : runs)
      for (const auto& c : cls) {
        const double v = class_iou(*r, c);
        if (std::isfinite(v)) bars.push_back({{"run", r->name}, {"class", c}, {"IoU", std::round(v * 1e6) / 1e4}});
      }
    if (!bars.empty()) {
      json s = vl_base("Per-class IoU");
      s["data"] = {{"values", bars}};
      s["width"] = std::max<int>(360, int(cls.size() * runs.size() * 12));
      s["height"] = 240;
      s["mark"] = "bar";
      json sort = json::array();
      for (const auto& c : cls) sort.push_back(c);
      s["encoding"] = {{"x", {{"field", "class"}, {"type", "nominal"}, {"sort", sort}, {"title", nullptr}}},
                       {"xOffset", {{"field", "run"}}},
                       {"y", {{"field", "IoU"}, {"type", "quantitative"}, {"title", "IoU (%)"}}},
                       {"color", {{"field", "run"}, {"type", "nominal"}}},
                       {"tooltip", {{{"field", "run"}}, {{"field", "class"}}, {{"field", "IoU"}}}}};
      emit_chart({"per_class", "", "Per-class IoU (%) of every run.", s});
    }
    // Confidence intervals as error bars.
    json ci = json::array();
    for (const Run* r : runs)
      for (const char* k : {"mIoU", "RayIoU"}) {
        const double v = result_metric(*r, k);
        if (!std::isfinite(v)) continue;
        const auto c = ci_of(*r, k);
        json row = {{"run", r->name}, {"metric", k}, {"value", std::round(v * 1e6) / 1e4}};
        if (std::isfinite(c.first) && std::isfinite(c.second))
          row["lo"] = std::round(c.first * 1e6) / 1e4, row["hi"] = std::round(c.second * 1e6) / 1e4;
        ci.push_back(row);
      }
    if (!ci.empty()) {
      json s = vl_base("mIoU and RayIoU with 95% confidence intervals");
      s["data"] = {{"values", ci}};
      s["facet"] = {{"column", {{"field", "metric"}, {"type", "nominal"}, {"title", nullptr}, {"sort", {"mIoU", "RayIoU"}}}}};
      s["resolve"] = {{"scale", {{"y", "independent"}}}};
      s["spec"] = {{"width", 280},
                   {"height", 220},
                   {"layer",
                    {{{"mark", "bar"},
                      {"encoding",
                       {{"x", {{"field", "run"}, {"type", "nominal"}, {"title", nullptr}}},
                        {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}}},
                        {"color", {{"field", "run"}, {"type", "nominal"}, {"legend", nullptr}}}}}},
                     {{"mark", {{"type", "errorbar"}, {"ticks", true}}},
                      {"encoding",
                       {{"x", {{"field", "run"}, {"type", "nominal"}}},
                        {"y", {{"field", "lo"}, {"type", "quantitative"}, {"title", "%"}}},
                        {"y2", {{"field", "hi"}}}}}}}}};
      emit_chart({"ci", "", "Bars: the metric; whiskers: bootstrap 95% CI over clips (absent when the result has none).",
                  s});
    }
    loss_charts();
    body << "</section>\n";
  }

  void loss_charts() {
    // Loss terms only: the epoch, the learning rate and the clock are not losses.
    csv_chart(&Run::loss_log, "loss_log", {"epoch", "lr", "seconds"}, "losses", "Training losses",
              "Loss logs of the runs that provide one (total and each term, per step).");
    csv_chart(&Run::val_log, "val_log", {"frames", "seconds"}, "val_curves", "Validation metrics during training",
              "The train.eval_every evaluations (docs/TRAINING.md): mIoU, geometric IoU and RayIoU (fractions) on the "
              "first frames of each validation clip, against the training step.",
              true);
  }

  void csv_chart(fs::path Run::*log, const char* key, const std::set<std::string>& skip, const char* id,
                 const char* title, const char* caption, bool points = false) {
    json rows = json::array();
    for (const auto& r : m.runs) {
      const fs::path& path = r.*log;
      if (path.empty()) continue;
      std::istringstream in(read_file(path));
      std::string line;
      std::vector<std::string> hdr;
      size_t ln = 0;
      while (std::getline(in, line)) {
        ++ln;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string x;
        while (std::getline(ss, x, ',')) f.push_back(x);
        if (hdr.empty()) {
          hdr = f;
          if (hdr.size() < 2)
            throw InputError(r.where + ": " + key + " " + path.string() + ": expected a CSV header 'step,<loss>,...'");
          continue;
        }
        if (f.size() != hdr.size())
          throw InputError(r.where + ": " + key + " " + path.string() + ":" + std::to_string(ln) + ": " +
                           std::to_string(f.size()) + " fields, the header has " + std::to_string(hdr.size()));
        double step;
        try {
          step = std::stod(f[0]);
        } catch (...) {
          throw InputError(r.where + ": " + key + " " + path.string() + ":" + std::to_string(ln) + ": '" + f[0] +
                           "' is not a number");
        }
        for (size_t c = 1; c < f.size(); ++c) {
          char* end = nullptr;
          const double v = std::strtod(f[c].c_str(), &end);
          if (end == f[c].c_str() || !std::isfinite(v) || skip.count(hdr[c])) continue;  // blank / nan: gaps
          rows.push_back({{"run", r.name}, {"series", hdr[c]}, {"step", step}, {"value", v}});
        }
      }
    }
    if (rows.empty()) return;
    json s = vl_base(title);
    s["data"] = {{"values", rows}};
    s["facet"] = {{"field", "series"}, {"type", "nominal"}, {"title", nullptr}};
    s["columns"] = 3;  // wrapped: one panel per series, three to a row
    s["resolve"] = {{"scale", {{"y", "independent"}}}};
    s["spec"] = {{"width", 260},
                 {"height", 180},
                 {"mark", {{"type", "line"}, {"point", points}}},
                 {"encoding",
                  {{"x", {{"field", "step"}, {"type", "quantitative"}}},
                   {"y", {{"field", "value"}, {"type", "quantitative"}, {"scale", {{"zero", false}}}}},
                   {"color", {{"field", "run"}, {"type", "nominal"}}}}}};
    emit_chart({id, "", caption, s});
  }

  void ablations() {
    if (m.ablations.empty()) return;
    body << "<section id=\"ablations\"><h2>Ablations</h2>\n";
    for (size_t ai = 0; ai < m.ablations.size(); ++ai) {
      const Ablation& a = m.ablations[ai];
      std::vector<Run> rv;
      for (const auto& n : a.runs)
        for (const auto& r : m.runs)
          if (r.name == n) rv.push_back(r);
      const auto rays = ray_columns(rv);
      Table t;
      t.id = "ablation_" + a.name;
      t.title = "Ablation: " + a.title;
      t.caption = "IoU in %, best per column in bold; delta against the first row.";
      t.header = {a.variable, "Run", "mIoU", "delta mIoU"};
      t.best = {0, 0, 1, 0};
      for (const auto& k : rays) t.header.push_back(k), t.best.push_back(1);
      const double base = rv.empty() ? kNaN : result_metric(rv.front(), "mIoU");
      json data = json::array();
      bool numeric = true;
      for (const auto& r : rv) numeric &= variable_value(r, a.variable).is_number();
      for (size_t i = 0; i < rv.size(); ++i) {
        const Run& r = rv[i];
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
      emit_table(add_table(t));
      if (!data.empty()) {
        json s = vl_base(a.title);
        s["data"] = {{"values", data}};
        s["width"] = 360;
        s["height"] = 220;
        json x = {{"field", "x"}, {"title", a.variable}};
        if (numeric) x["type"] = "quantitative", x["scale"] = {{"zero", false}};
        else x["type"] = "ordinal", x["sort"] = {{"field", "order"}};
        s["mark"] = {{"type", "line"}, {"point", true}};
        s["encoding"] = {{"x", x},
                         {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}, {"scale", {{"zero", false}}}}},
                         {"color", {{"field", "metric"}, {"type", "nominal"}}},
                         {"tooltip", {{{"field", "run"}}, {{"field", "value"}}}}};
        emit_chart({"ablation_" + std::to_string(ai), "", "Ablation curve: " + a.title + " (mIoU and RayIoU, %).", s});
      }
    }
    body << "</section>\n";
  }

  // The regression gate's outcome: a PASS / FAIL line a CI reader sees first, then every check.
  void gate() {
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
    body << "<section id=\"gate\"><h2>Regression gate</h2>\n<p class=\"" << (pass ? "gate-pass" : "gate-fail")
         << "\"><b>" << (pass ? "PASS" : "FAIL") << "</b>: "
         << (pass ? "every check passed (" + std::to_string(t.rows.size()) + ")"
                  : std::to_string(failed) + " of " + std::to_string(t.rows.size()) + " checks failed")
         << "</p>\n";
    emit_table(add_table(t));
    body << "</section>\n";
  }

  void fidelity() {
    if (m.fidelity.empty()) return;
    const json f = read_json_file(m.fidelity, m.path.string() + ": fidelity");
    Table t;
    t.id = "fidelity";
    t.title = "Annotation fidelity";
    t.caption = "from " + m.fidelity.filename().string() + " (values as written).";
    t.header = {"Measure", "Value"};
    t.best = {0, 0};
    std::vector<Table> matrices;  // objects of like records (e.g. per-class tp/fp/fn/iou) as their own tables
    auto value_cell = [](const json& e) {
      if (e.is_number_integer() || e.is_number_unsigned()) return num_cell(e.get<double>(), 0);
      if (e.is_number()) return num_cell(e.get<double>(), 4);
      return text_cell(e.is_string() ? e.get<std::string>() : e.dump());
    };
    auto is_matrix = [](const json& j) {
      if (!j.is_object() || j.size() < 2) return false;
      std::vector<std::string> keys;
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!it->is_object() || it->empty()) return false;
        std::vector<std::string> k;
        for (auto c = it->begin(); c != it->end(); ++c) {
          if (!c->is_primitive()) return false;
          k.push_back(c.key());
        }
        if (keys.empty()) keys = k;
        else if (k != keys) return false;
      }
      return true;
    };
    std::function<void(const json&, const std::string&)> walk = [&](const json& j, const std::string& key) {
      if (is_matrix(j)) {
        Table mt;
        mt.id = "fidelity_" + std::to_string(matrices.size() + 1);
        mt.title = "Annotation fidelity: " + key;
        mt.header = {"" };
        for (auto c = j.begin()->begin(); c != j.begin()->end(); ++c) mt.header.push_back(c.key());
        mt.best.assign(mt.header.size(), 0);
        for (auto it = j.begin(); it != j.end(); ++it) {
          std::vector<TableCell> row{text_cell(it.key())};
          for (auto c = it->begin(); c != it->end(); ++c) row.push_back(value_cell(*c));
          mt.rows.push_back(row);
        }
        matrices.push_back(mt);
      } else if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) walk(*it, key.empty() ? it.key() : key + "." + it.key());
      } else if (j.is_array() && j.size() <= 16 && std::all_of(j.begin(), j.end(), [](const json& e) { return e.is_primitive(); })) {
        std::string s;
        for (const auto& e : j) s += (s.empty() ? "" : ", ") + (e.is_number() ? fmt(e.get<double>(), 4) : setting_text(e));
        t.rows.push_back({text_cell(key), text_cell(s)});
      } else if (j.is_array()) {
        for (size_t i = 0; i < j.size(); ++i) walk(j[i], key + "[" + std::to_string(i) + "]");
      } else {
        t.rows.push_back({text_cell(key), value_cell(j)});
      }
    };
    walk(f, "");
    if (t.rows.empty() && matrices.empty()) throw InputError(m.fidelity.string() + ": fidelity JSON holds no values");
    body << "<section id=\"fidelity\"><h2>Annotation fidelity</h2>\n";
    if (!t.rows.empty()) emit_table(add_table(t));
    for (auto& mt : matrices) emit_table(add_table(mt));
    body << "</section>\n";
  }

  void write_img(const std::string& name, const cv::Mat& img) {
    write_png(out / "img" / name, img);
    ++images;
  }

  void gallery_bare() {
    const ClassSet cs = m.classes.find('/') != std::string::npos || m.classes.find(".yaml") != std::string::npos
                            ? ClassSet::load(resolve(m, m.classes))
                            : ClassSet::builtin(m.classes);
    Renderer renderer;
    RenderOptions ro;
    ro.width = opt.image_width;
    ro.height = opt.image_height;
    int n = 0;
    for (const auto& it : m.gallery) {
      if (it.gt.empty()) continue;
      const OccupancyFrame gt = read_occupancy(it.gt, std::nullopt, false);
      GridSpec g = GridSpec::humanoid();
      if (gt.dims == GridSpec::occ3d().dims) g = GridSpec::occ3d();
      if (gt.dims != g.dims)
        throw InputError(it.gt.string() + ": semantics shape matches neither the humanoid nor the occ3d grid");
      const ViewCamera cam = view_by_name(m.gallery_view, g, double(ro.width) / ro.height);
      const std::string stem = "gallery_" + std::to_string(n++);
      body << "<div class=\"frame\"><h3>" << html_escape(it.title) << "</h3>\n";
      if (!it.pred.empty()) {
        const OccupancyFrame pr = read_occupancy(it.pred, gt.dims, false);
        const auto p = comparison_panel(renderer, g, cs, gt.semantics, pr.semantics, cam, ro,
                                        gt.mask_camera.empty() ? nullptr : &gt.mask_camera);
        write_img(stem + "_comparison.png", p.image);
        body << figure("img/" + stem + "_comparison.png", "ground truth | prediction | error view (TP " +
                                                              std::to_string(p.counts.count[1]) + ", FP " +
                                                              std::to_string(p.counts.count[2]) + ", FN " +
                                                              std::to_string(p.counts.count[3]) + ", wrong class " +
                                                              std::to_string(p.counts.count[4]) + ")");
      } else {
        write_img(stem + "_occupancy.png", render_grid(renderer, g, gt.semantics, VoxelPalette::from_classes(cs), cam, ro));
        body << figure("img/" + stem + "_occupancy.png", "ground truth");
      }
      if (m.gallery_animate) {
        RenderOptions small = ro;
        small.width = std::min(ro.width, 480);
        small.height = std::min(ro.height, 270);
        small.msaa_samples = 0;
        AnimationOptions ao;
        write_animated_webp(out / "img" / (stem + "_turntable.webp"),
                            turntable_frames(renderer, g, gt.semantics, VoxelPalette::from_classes(cs), small, 12), ao);
        ++images;
        body << figure("img/" + stem + "_turntable.webp", "turntable of the ground truth (animated WebP)");
      }
      body << "</div>\n";
    }
  }

  static std::string figure(const std::string& src, const std::string& caption) {
    return "<figure class=\"img\"><a href=\"" + html_escape(src) + "\"><img src=\"" + html_escape(src) +
           "\" alt=\"" + html_escape(caption) + "\" loading=\"eager\"></a><figcaption>" + html_escape(caption) +
           "</figcaption></figure>\n";
  }

#ifdef HOCC_RENDER_HAS_DATA
  std::optional<Dataset> ds;

  void dataset_summary() {
    if (m.dataset.empty()) return;
    ds = Dataset::open(m.dataset);
    const auto clips = ds->split(m.split);
    Table t;
    t.id = "dataset";
    t.title = "Dataset";
    t.caption = ds->meta().name + " (" + ds->meta().scene_type + "), split " + m.split + ", grid " + ds->grid().describe();
    t.header = {"Split", "Clips", "Frames", "Labelled frames"};
    t.best = {0, 0, 0, 0};
    std::vector<std::string> splits;
    for (const auto& [name, cl] : ds->meta().splits) splits.push_back(name);
    if (std::find(splits.begin(), splits.end(), "all") == splits.end()) splits.push_back("all");
    for (const auto& sp : splits) {
      size_t frames = 0, labelled = 0;
      const auto cl = ds->split(sp);
      for (const auto& c : cl)
        for (const auto& f : ds->clip(c).frames) {
          ++frames;
          labelled += ds->has_labels(c, f.id);
        }
      t.rows.push_back({text_cell(sp), num_cell(double(cl.size()), 0), num_cell(double(frames), 0),
                        num_cell(double(labelled), 0)});
    }
    body << "<section id=\"dataset\"><h2>Dataset</h2>\n";
    emit_table(add_table(t));
    // Class frequencies over (up to max_frames, evenly spaced) labelled frames of the split.
    std::vector<std::pair<std::string, std::string>> frames;
    for (const auto& c : clips)
      for (const auto& f : ds->clip(c).frames)
        if (ds->has_labels(c, f.id)) frames.emplace_back(c, f.id);
    if (!frames.empty()) {
      const size_t n = std::min<size_t>(frames.size(), size_t(std::max(1, m.dataset_max_frames)));
      const ClassSet& cs = ds->classes();
      std::vector<double> count(256, 0);
      for (size_t k = 0; k < n; ++k) {
        const auto& [c, f] = frames[k * frames.size() / n];
        for (uint8_t v : ds->read_labels(c, f).semantics) count[v] += 1;
      }
      double occupied = 0;
      for (const auto& ci : cs.classes)
        if (ci.id != cs.free_id) occupied += count[ci.id];
      Table ft;
      ft.id = "class_frequencies";
      ft.title = "Class frequencies";
      ft.caption = "share of occupied voxels over " + std::to_string(n) + " labelled frames of split " + m.split + ".";
      ft.header = {"Class", "Voxels", "Share of occupied (%)"};
      ft.best = {0, 0, 0};
      json data = json::array();
      for (const auto& ci : cs.classes) {
        if (ci.id == cs.free_id) continue;
        const double share = occupied > 0 ? count[ci.id] / occupied : kNaN;
        ft.rows.push_back({text_cell(ci.name), num_cell(count[ci.id], 0), pct_cell(share)});
        if (count[ci.id] > 0) {
          char col[8];
          std::snprintf(col, sizeof(col), "#%02x%02x%02x", ci.color[0], ci.color[1], ci.color[2]);
          data.push_back({{"class", ci.name}, {"share", std::round(share * 1e8) / 1e6}, {"color", col}});
        }
      }
      emit_table(add_table(ft));
      if (!data.empty()) {
        json s = vl_base("Class frequencies");
        s["data"] = {{"values", data}};
        s["width"] = 420;
        s["height"] = 220;
        s["mark"] = "bar";
        s["encoding"] = {{"x", {{"field", "class"}, {"type", "nominal"}, {"sort", "-y"}, {"title", nullptr}}},
                         {"y", {{"field", "share"}, {"type", "quantitative"}, {"scale", {{"type", "log"}}},
                                {"title", "share of occupied voxels (%)"}}},
                         {"color", {{"field", "color"}, {"type", "nominal"}, {"scale", nullptr}, {"legend", nullptr}}}};
        emit_chart({"class_freq", "", "Class frequencies (log scale), coloured by the class palette.", s});
      }
    }
    body << "</section>\n";
  }

  void gallery_dataset() {
    std::vector<GalleryItem> items;
    for (const auto& it : m.gallery)
      if (it.gt.empty()) items.push_back(it);
    if (items.empty() && m.gallery.empty()) {
      // Evenly spaced labelled frames of the split.
      std::vector<GalleryItem> all;
      for (const auto& c : ds->split(m.split))
        for (const auto& f : ds->clip(c).frames)
          if (ds->has_labels(c, f.id)) all.push_back({c + "/" + f.id, c, f.id, {}, {}});
      const size_t n = std::min<size_t>(all.size(), size_t(std::max(0, m.gallery_max)));
      for (size_t k = 0; k < n; ++k) items.push_back(all[k * all.size() / n]);
    }
    if (items.empty()) return;
    const Run* run = nullptr;
    for (const auto& r : m.runs)
      if (r.name == m.gallery_run) run = &r;
    if (run && run->predictions.empty())
      throw InputError(m.path.string() + ": gallery run '" + run->name + "' has no 'predictions' folder");
    Renderer renderer;
    FrameViewOptions fo;
    fo.render.width = opt.image_width;
    fo.render.height = opt.image_height;
    fo.view = m.gallery_view;
    fo.tile_width = std::max(160, opt.image_width / 2);
    std::map<std::string, std::vector<cv::Mat>> seq;
    for (const auto& it : items) {
      std::optional<OccupancyFrame> pred;
      if (run) {
        bool found = false;
        for (const fs::path& p : {run->predictions / it.clip / it.frame / "labels.npz",
                                  run->predictions / it.clip / (it.frame + ".npz")})
          if (!found && fs::exists(p)) pred = read_occupancy(p, ds->grid().dims, false), found = true;
        if (!found)
          throw InputError(run->where + ": predictions " + run->predictions.string() + ": no prediction for " +
                           it.clip + "/" + it.frame);
      }
      const auto views = frame_views(renderer, *ds, it.clip, it.frame, pred ? &*pred : nullptr, fo);
      body << "<div class=\"frame\"><h3>" << html_escape(it.title) << (run ? " - " + html_escape(run->name) : "")
           << "</h3>\n";
      for (const auto& v : views) {
        const std::string file = it.clip + "_" + it.frame + "_" + v.name + ".png";
        write_img(file, v.image);
        body << figure("img/" + file, v.caption);
        if (v.name == (pred ? "comparison" : "occupancy")) {
          cv::Mat small;
          cv::resize(v.image, small, cv::Size(v.image.cols / 2, v.image.rows / 2), 0, 0, cv::INTER_AREA);
          seq[it.clip].push_back(small);
        }
      }
      body << "</div>\n";
    }
    if (m.gallery_animate)
      for (const auto& [clip, frames] : seq)
        if (frames.size() >= 2) {
          write_animated_webp(out / "img" / (clip + "_sequence.webp"), frames, AnimationOptions{});
          ++images;
          body << figure("img/" + clip + "_sequence.webp", "clip " + clip + ": the gallery frames as an animation");
        }
  }
#endif

  void gallery() {
    if (!m.has_gallery && m.dataset.empty()) return;
    body << "<section id=\"gallery\"><h2>Gallery</h2>\n";
    bool dataset_items = false;
    for (const auto& it : m.gallery) dataset_items |= it.gt.empty();
    gallery_bare();
    if (dataset_items || (m.gallery.empty() && !m.dataset.empty())) {
#ifdef HOCC_RENDER_HAS_DATA
      if (!ds) throw InputError(m.path.string() + ": gallery frames by clip/frame need a 'dataset'");
      gallery_dataset();
#else
      throw InputError(m.path.string() + ": gallery frames from a dataset need hocc_data in this build");
#endif
    }
    body << "</section>\n";
  }

  static std::string run_cmd(const std::string& cmd) {
    std::string out;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[256];
      while (std::fgets(buf, sizeof(buf), p)) out += buf;
      ::pclose(p);
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
  }

  static std::string machine_here() {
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

  void provenance() {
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
    std::string commit = pstr("git_commit");
    std::string commit_note = "from the manifest";
    if (commit.empty()) {
      commit = run_cmd("git -C '" + std::string(HOCC_SOURCE_DIR) + "' rev-parse HEAD 2>/dev/null");
      commit_note = "of the source tree that wrote the report";
    }
    t.rows.push_back({text_cell("git commit"), text_cell(commit.empty() ? "unknown" : commit + " (" + commit_note + ")")});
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
    body << "<section id=\"provenance\"><h2>Provenance</h2>\n";
    emit_table(add_table(t));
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
      emit_table(add_table(tt));
    }
    // Configs: the files named by the manifest and each result's metric configuration, verbatim.
    fs::create_directories(out / "provenance");
    write_file_atomically(out / "provenance" / "manifest.json", read_file(m.path));
    body << "<h3>Configurations</h3>\n";
    std::vector<fs::path> cfgs;
    if (const json* c = jptr(p, "configs")) {
      if (!c->is_array()) throw InputError(m.path.string() + ": provenance.configs must be a list of paths");
      for (const auto& e : *c) {
        if (!e.is_string()) throw InputError(m.path.string() + ": provenance.configs: expected paths");
        cfgs.push_back(resolve(m, e.get<std::string>()));
      }
    }
    for (const auto& r : m.runs)
      if (!r.config_path.empty()) cfgs.push_back(r.config_path);
    std::set<std::string> done;
    for (const auto& c : cfgs) {
      if (!done.insert(c.string()).second) continue;
      if (!fs::exists(c)) throw InputError(m.path.string() + ": config " + c.string() + ": file missing");
      const std::string text = read_file(c);
      const std::string name = std::to_string(done.size()) + "_" + c.filename().string();
      write_file_atomically(out / "provenance" / name, text);
      body << "<details><summary>" << html_escape(c.string()) << " (<a href=\"provenance/" << html_escape(name)
           << "\">file</a>)</summary><pre>" << html_escape(text) << "</pre></details>\n";
    }
    for (const auto& r : m.runs)
      if (const json* c = jptr(r.result, "config"))
        body << "<details><summary>metric configuration of run " << html_escape(r.name) << "</summary><pre>"
             << html_escape(c->dump(2)) << "</pre></details>\n";
    body << "</section>\n";
  }

  std::string page() const {
    std::ostringstream o;
    o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << html_escape(m.title)
      << "</title>\n<style>\n"
         "body{font-family:sans-serif;margin:24px auto;max-width:1500px;color:#222;padding:0 16px}\n"
         "h1{margin-bottom:4px} h2{border-bottom:1px solid #ccc;padding-bottom:4px;margin-top:36px}\n"
         "nav a{margin-right:14px}\n"
         "figure{margin:14px 0} figcaption{font-size:13px;color:#444;margin:4px 0}\n"
         ".table{overflow-x:auto} table{border-collapse:collapse;font-size:13px}\n"
         "th,td{border:1px solid #ccc;padding:3px 7px;white-space:nowrap} th{background:#f2f2f2}\n"
         "td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
         "td.best{font-weight:bold;background:#dcefd8}\n"
         ".gate-pass{background:#dcefd8;padding:6px 10px;display:inline-block}\n"
         ".gate-fail{background:#f7d4d0;padding:6px 10px;display:inline-block}\n"
         ".files{font-size:12px} .chart-box{display:inline-block;vertical-align:top;margin-right:20px}\n"
         ".img img{max-width:100%;border:1px solid #ddd} .frame{margin-bottom:28px}\n"
         "pre{background:#f7f7f7;padding:8px;overflow-x:auto;font-size:12px}\n"
         "</style>\n"
         "<script src=\"assets/vega.min.js\"></script>\n"
         "<script src=\"assets/vega-lite.min.js\"></script>\n"
         "<script src=\"assets/vega-embed.min.js\"></script>\n"
         "</head><body>\n<h1>"
      << html_escape(m.title) << "</h1>\n";
    if (!m.description.empty()) o << "<p>" << html_escape(m.description) << "</p>\n";
    o << "<nav><a href=\"#benchmark\">Benchmark</a>" << (m.gate.empty() ? "" : "<a href=\"#gate\">Gate</a>")
      << "<a href=\"#charts\">Charts</a>"
      << (m.ablations.empty() ? "" : "<a href=\"#ablations\">Ablations</a>")
      << (m.dataset.empty() ? "" : "<a href=\"#dataset\">Dataset</a>")
      << (m.fidelity.empty() ? "" : "<a href=\"#fidelity\">Fidelity</a>")
      << (m.has_gallery || !m.dataset.empty() ? "<a href=\"#gallery\">Gallery</a>" : "")
      << "<a href=\"#provenance\">Provenance</a></nav>\n";
    o << body.str();
    for (const auto& c : charts) {
      std::string spec = c.spec.dump();
      // Keep "</script>" inside strings from closing the element ("<\/" is the same JSON string).
      for (size_t pos = 0; (pos = spec.find("</", pos)) != std::string::npos; pos += 3) spec.replace(pos, 2, "<\\/");
      o << "<script type=\"application/json\" class=\"vl-spec\" data-target=\"chart-" << html_escape(c.id) << "\">"
        << spec << "</script>\n";
    }
    o << "<script>\n"
         "document.querySelectorAll('script.vl-spec').forEach(function (s) {\n"
         "  var el = document.getElementById(s.dataset.target);\n"
         "  vegaEmbed(el, JSON.parse(s.textContent), {renderer: 'canvas', actions: false})\n"
         "    .then(function () { el.setAttribute('data-drawn', '1'); })\n"
         "    .catch(function (e) { el.textContent = 'chart failed: ' + e; console.error('chart ' + s.dataset.target + ': ' + e); });\n"
         "});\n"
         "</script>\n</body></html>\n";
    return o.str();
  }
};

}  // namespace

ReportSummary write_report(const ReportOptions& opt) {
  if (fs::exists(opt.out) && !opt.force) throw InputError(opt.out.string() + ": exists (pass --force to replace it)");
  Builder b;
  b.opt = opt;
  b.m = read_manifest(opt.manifest);  // every result is read and checked before anything is written
  for (const char* f : {"vega.min.js", "vega-lite.min.js", "vega-embed.min.js"})
    if (!fs::exists(report_asset_dir() / f))
      throw InputError(report_asset_dir().string() + ": bundled chart library " + f +
                       " missing (set HOCC_RENDER_ASSETS to the render/assets folder)");
  StagingDir staging(opt.out, true);
  b.out = staging.path();
  fs::create_directories(b.out / "assets");
  fs::create_directories(b.out / "tables");
  fs::create_directories(b.out / "img");
  for (const auto& e : fs::directory_iterator(report_asset_dir()))
    if (e.is_regular_file()) fs::copy_file(e.path(), b.out / "assets" / e.path().filename());
  b.main_table();
  b.gate();
  b.charts_section();
  b.ablations();
#ifdef HOCC_RENDER_HAS_DATA
  b.dataset_summary();
#else
  if (!b.m.dataset.empty()) throw InputError(opt.manifest.string() + ": dataset summaries need hocc_data in this build");
#endif
  b.fidelity();
  b.gallery();
  b.provenance();
  for (const auto& t : b.tables) {
    write_file_atomically(b.out / "tables" / (t.id + ".md"), t.markdown());
    write_file_atomically(b.out / "tables" / (t.id + ".csv"), t.csv());
  }
  write_file_atomically(b.out / "index.html", b.page());
  staging.commit();
  return {b.m.runs.size(), b.tables.size(), b.charts.size(), b.images};
}

}  // namespace hocc::render
