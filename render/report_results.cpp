#include "render/report_results.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace hocc::render::report {

using json = nlohmann::json;

const json* jptr(const json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

double json_num(const json* j) {
  if (!j || !j->is_number()) return kNaN;
  return j->get<double>();
}

std::vector<std::string> class_columns(const std::vector<const Run*>& runs) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const Run* r : runs) {
    std::vector<std::string> cls;
    const json* cfg = jptr(r->result, "config");
    const json* cl = cfg ? jptr(*cfg, "classes") : nullptr;
    const json* names = cl ? jptr(*cl, "names") : nullptr;
    const json* ev = cl ? jptr(*cl, "evaluated") : nullptr;
    if (names && ev && names->is_array() && ev->is_array()) {
      for (const auto& id : *ev)
        if (id.is_number_integer() && id.get<int>() >= 0 && id.get<size_t>() < names->size() &&
            (*names)[id.get<size_t>()].is_string())
          cls.push_back((*names)[id.get<size_t>()].get<std::string>());
    } else if (const json* iou = jptr(r->result, "IoU")) {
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

std::vector<std::string> ray_columns(const std::vector<const Run*>& runs) {
  std::map<std::string, std::vector<std::pair<double, std::string>>> by_variant;
  static const std::regex re(R"(^(RayIoU[A-Za-z0-9_\-]*)(@([0-9.]+))?$)");
  for (const Run* r : runs)
    for (auto it = r->result.begin(); it != r->result.end(); ++it) {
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
  std::stable_sort(variants.begin(), variants.end(),
                   [](const std::string& a, const std::string& b) { return (a == "RayIoU") > (b == "RayIoU"); });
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

json variable_value(const Run& r, const std::string& var) {
  if (var == "frames") return std::isfinite(r.frames) ? json(r.frames) : json(nullptr);
  if (var == "params_m") return std::isfinite(r.params_m) ? json(r.params_m) : json(nullptr);
  if (var == "modality") return r.modality;
  if (var == "method") return r.method;
  const std::string key = var.rfind("settings.", 0) == 0 ? var.substr(9) : var;
  const json* v = jptr(r.settings, key);
  return v ? *v : json(nullptr);
}

}  // namespace hocc::render::report
