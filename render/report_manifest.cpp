#include "render/report_manifest.h"

#include <cmath>
#include <set>

#include "core/error.h"
#include "core/names.h"
#include "core/json_fields.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render::report {

std::vector<const Run*> Manifest::main_runs() const {
  std::vector<const Run*> v;
  for (const auto& r : runs)
    if (r.in_main) v.push_back(&r);
  if (v.empty())
    for (const auto& r : runs) v.push_back(&r);
  return v;
}

fs::path Manifest::resolve(const std::string& p) const {
  const fs::path q(p);
  return q.is_absolute() ? q : dir / q;
}

namespace {

// The result at `path`, read and checked (`where` prefixes errors).
json read_result(const fs::path& path, const std::string& where) {
  const std::string res = where + ": result " + path.string();
  json r = read_json_file(path, where + ": result");
  if (!r.is_object()) throw InputError(res + ": not a JSON object");
  bool any = false;
  for (auto it = r.begin(); it != r.end(); ++it)
    if ((it.key() == "mIoU" || it.key().rfind("RayIoU", 0) == 0) && (it->is_number() || it->is_null())) any = true;
  if (!any) throw InputError(res + ": has neither mIoU nor RayIoU (is it a `hocc eval` RESULT.json?)");
  for (const char* k : {"mIoU", "RayIoU"})
    if (r.contains(k) && !r[k].is_number() && !r[k].is_null())
      throw InputError(res + ": field '" + k + "' must be a number or null");
  if (r.contains("IoU") && !r["IoU"].is_object())
    throw InputError(res + ": field 'IoU' must map class names to values");
  return r;
}

// `v` with each number (or null) replaced by the mean of the numbers at the same place in `docs`
// (null when none is a number); objects recurse; anything else is kept as it is.
json mean_leaf(const json& v, const std::vector<const json*>& docs) {
  if (v.is_object()) {
    json o = json::object();
    for (auto it = v.begin(); it != v.end(); ++it) {
      std::vector<const json*> sub;
      for (const json* d : docs)
        if (d && d->is_object() && d->contains(it.key())) sub.push_back(&(*d)[it.key()]);
      o[it.key()] = mean_leaf(*it, sub);
    }
    return o;
  }
  if (!v.is_number() && !v.is_null()) return v;
  double sum = 0;
  size_t n = 0;
  for (const json* d : docs)
    if (d->is_number()) sum += d->get<double>(), ++n;
  return n ? json(sum / double(n)) : json(nullptr);
}

// The result a multi-seed row shows: each metric (mIoU, RayIoU*, geometric IoU, per-class IoU,
// precision, recall, bands) averaged over the seeds; the rest from the first seed, but no ci95.
json mean_result(const std::vector<json>& docs) {
  json out = docs.front();
  for (auto it = out.begin(); it != out.end(); ++it) {
    const std::string& k = it.key();
    const bool metric = k == "mIoU" || k == "geometric_IoU" || k.rfind("RayIoU", 0) == 0 || k == "IoU" ||
                        k == "precision" || k == "recall" || k == "bands";
    if (!metric) continue;
    std::vector<const json*> at;
    for (const json& d : docs)
      if (d.contains(k)) at.push_back(&d[k]);
    *it = mean_leaf(*it, at);
  }
  out["ci95"] = {{"mIoU", nullptr}, {"note", "mean of " + std::to_string(docs.size()) + " seeds"}};
  return out;
}

// One entry of `runs`, its result read and checked.
Run read_run(const Manifest& m, const json& entry, size_t i, std::set<std::string>& names) {
  Run r;
  r.where = m.path.string() + ": runs[" + std::to_string(i) + "]";
  JsonFields ro(entry, r.where);
  r.name = ro.str("name");
  r.where += " (" + r.name + ")";
  ro.set_where(r.where);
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
  r.seed = ro.str("seed", "");
  r.init_from = ro.str("init_from", "");
  r.result_path = m.resolve(ro.str("result"));
  if (auto v = ro.opt_str("config")) r.config_path = m.resolve(*v);
  if (auto v = ro.opt_str("loss_log")) r.loss_log = m.resolve(*v);
  if (auto v = ro.opt_str("val_log")) r.val_log = m.resolve(*v);
  if (const json* ref = ro.opt("reference")) {
    if (!ref->is_boolean()) throw InputError(r.where + ": reference must be true or false");
    r.reference = ref->get<bool>();
  }
  if (auto v = ro.opt_str("predictions")) r.predictions = m.resolve(*v);
  std::vector<std::pair<int, fs::path>> seeded;
  if (const json* sr = ro.opt("seed_results")) {
    if (!sr->is_array() || sr->size() < 2)
      throw InputError(r.where + ": seed_results must be a list of at least 2 {seed, result}");
    for (size_t k = 0; k < sr->size(); ++k) {
      JsonFields so((*sr)[k], r.where + ": seed_results[" + std::to_string(k) + "]");
      const double sd = so.num("seed", kNaN);
      if (!(sd >= 0 && sd == std::floor(sd))) throw InputError(so.where() + ": seed must be an integer >= 0");
      seeded.emplace_back(int(sd), m.resolve(so.str("result")));
      so.str("name", "");
      so.finish();
    }
  }
  ro.finish();
  r.result = read_result(r.result_path, r.where);
  for (size_t k = 0; k < seeded.size(); ++k) {
    r.seeds.push_back(seeded[k].first);
    r.seed_paths.push_back(seeded[k].second);
    r.seed_results.push_back(read_result(seeded[k].second, r.where + ": seed_results[" + std::to_string(k) + "]"));
  }
  if (!r.seed_results.empty()) r.result = mean_result(r.seed_results);
  if (!r.config_path.empty() && !fs::exists(r.config_path))
    throw InputError(r.where + ": config " + r.config_path.string() + ": file missing");
  if (!r.loss_log.empty() && !fs::exists(r.loss_log))
    throw InputError(r.where + ": loss_log " + r.loss_log.string() + ": file missing");
  if (!r.val_log.empty() && !fs::exists(r.val_log))
    throw InputError(r.where + ": val_log " + r.val_log.string() + ": file missing");
  return r;
}

Ablation read_ablation(const json& entry, const std::string& where, const std::set<std::string>& names) {
  Ablation a;
  JsonFields ao(entry, where);
  a.name = ao.str("name");
  if (!is_safe_name(a.name))  // the report's table files are named after it
    throw InputError(where + ": name '" + a.name + "': expected " + kSafeNameRule);
  a.title = ao.str("title", a.name);
  a.variable = ao.str("variable");
  const json& rl = ao.get("runs");
  if (!rl.is_array() || rl.empty()) throw InputError(where + ": 'runs' must be a non-empty list of run names");
  for (const auto& n : rl) {
    if (!n.is_string() || !names.count(n.get<std::string>()))
      throw InputError(where + ": runs: '" + (n.is_string() ? n.get<std::string>() : n.dump()) +
                       "' is not the name of a run");
    a.runs.push_back(n.get<std::string>());
  }
  ao.finish();
  return a;
}

Finding read_finding(const json& entry, const std::string& where, const std::set<std::string>& names) {
  Finding f;
  JsonFields fo(entry, where);
  f.claim = fo.str("claim");
  f.better = fo.str("better");
  f.worse = fo.str("worse");
  for (const std::string* n : {&f.better, &f.worse})
    if (!names.count(*n)) throw InputError(where + ": '" + *n + "' is not the name of a run");
  const json& ml = fo.get("metrics");
  if (!ml.is_array() || ml.empty()) throw InputError(where + ": 'metrics' must be a non-empty list");
  for (const auto& k : ml) {
    if (!k.is_string() || (k != "mIoU" && k != "RayIoU" && k != "geometric_IoU" && k != "RayPQ"))
      throw InputError(where + ": metrics: " + k.dump() + " is not one of mIoU, RayIoU, geometric_IoU, RayPQ");
    f.metrics.push_back(k.get<std::string>());
  }
  f.report = fo.str("report", "");
  fo.finish();
  return f;
}

void read_gallery(Manifest& m, const json& g, const std::set<std::string>& names) {
  m.has_gallery = true;
  JsonFields go(g, m.path.string() + ": gallery");
  m.gallery_run = go.str("run", "");
  if (!m.gallery_run.empty() && !names.count(m.gallery_run))
    throw InputError(go.where() + ": run '" + m.gallery_run + "' is not the name of a run");
  m.gallery_view = go.str("view", m.gallery_view);
  m.gallery_max = int(go.num("max_frames", 3));
  if (const json* a = go.opt("animate")) m.gallery_animate = a->is_boolean() && a->get<bool>();
  if (const json* items = go.opt("frames")) {
    if (!items->is_array()) throw InputError(go.where() + ": 'frames' must be a list");
    for (size_t i = 0; i < items->size(); ++i) {
      JsonFields io((*items)[i], go.where() + ".frames[" + std::to_string(i) + "]");
      GalleryItem it;
      it.title = io.str("title", "");
      if (auto gt = io.opt_str("gt")) {
        it.gt = m.resolve(*gt);
        if (auto pred = io.opt_str("pred")) it.pred = m.resolve(*pred);
        if (it.title.empty()) it.title = it.gt.parent_path().filename().string() + "/" + it.gt.stem().string();
      } else {
        io.skip("pred");  // a prediction needs a ground truth: ignored without one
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

}  // namespace

Manifest read_manifest(const fs::path& path) {
  Manifest m;
  m.path = path;
  m.dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const std::string W = path.string();
  const json root = read_json_file(path, "manifest");
  JsonFields o(root, W);
  if (auto f = o.opt_str("format"))
    if (*f != "hocc-report-manifest/1") throw InputError(W + ": format '" + *f + "' is not hocc-report-manifest/1");
  m.title = o.str("title", m.title);
  m.description = o.str("description", "");
  m.classes = o.str("classes", m.classes);
  const json& runs = o.get("runs");
  if (!runs.is_array() || runs.empty()) throw InputError(W + ": 'runs' must be a non-empty list");
  std::set<std::string> names;
  for (size_t i = 0; i < runs.size(); ++i) m.runs.push_back(read_run(m, runs[i], i, names));
  if (const json* abl = o.opt("ablations")) {
    if (!abl->is_array()) throw InputError(W + ": 'ablations' must be a list");
    for (size_t i = 0; i < abl->size(); ++i)
      m.ablations.push_back(read_ablation((*abl)[i], W + ": ablations[" + std::to_string(i) + "]", names));
  }
  if (const json* fl = o.opt("findings")) {
    if (!fl->is_array()) throw InputError(W + ": 'findings' must be a list");
    for (size_t i = 0; i < fl->size(); ++i)
      m.findings.push_back(read_finding((*fl)[i], W + ": findings[" + std::to_string(i) + "]", names));
  }
  if (const json* d = o.opt("dataset")) {
    JsonFields dobj(*d, W + ": dataset");
    m.dataset = m.resolve(dobj.str("path"));
    m.split = dobj.str("split", "all");
    m.dataset_max_frames = int(dobj.num("max_frames", 200));
    dobj.finish();
  }
  if (auto v = o.opt_str("fidelity")) m.fidelity = m.resolve(*v);
  if (auto v = o.opt_str("gate")) m.gate = m.resolve(*v);
  if (auto v = o.opt_str("rig_coverage")) m.rig_coverage = m.resolve(*v);
  if (const json* g = o.opt("gallery")) read_gallery(m, *g, names);
  if (const json* p = o.opt("provenance")) {
    if (!p->is_object()) throw InputError(W + ": 'provenance' must be an object");
    m.provenance = *p;
  }
  o.finish();
  if (!m.fidelity.empty() && !fs::exists(m.fidelity))
    throw InputError(W + ": fidelity " + m.fidelity.string() + ": file missing");
  if (!m.gate.empty() && !fs::exists(m.gate)) throw InputError(W + ": gate " + m.gate.string() + ": file missing");
  if (!m.rig_coverage.empty() && !fs::exists(m.rig_coverage / "coverage.json"))
    throw InputError(W + ": rig_coverage " + (m.rig_coverage / "coverage.json").string() + ": file missing");
  return m;
}

}  // namespace hocc::render::report
