#include "eval/gate/gate.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/config.h"
#include "core/error.h"

namespace hocc::gate {

namespace {

using nlohmann::json;

GateConfig from_node(const ConfigNode& root) {
  GateConfig g;
  g.file = root.file();
  for (const ConfigNode& c : root.list("checks")) {
    Check k;
    k.metric = c.get<std::string>("metric");
    if (k.metric.empty() || k.metric.front() == '/' || k.metric.back() == '/')
      c.fail_key("metric", "expected a path like 'mIoU' or 'IoU/floor' (no leading or trailing '/')");
    if (c.has("max_drop_pp")) k.max_drop_pp = c.get<double>("max_drop_pp");
    if (c.has("min_pct")) k.min_pct = c.get<double>("min_pct");
    if (!k.max_drop_pp && !k.min_pct) c.fail("a check needs max_drop_pp and/or min_pct");
    if (k.max_drop_pp && !(*k.max_drop_pp >= 0 && std::isfinite(*k.max_drop_pp)))
      c.fail_key("max_drop_pp", "expected a finite number of percentage points >= 0");
    if (k.min_pct && !(*k.min_pct >= 0 && *k.min_pct <= 100)) c.fail_key("min_pct", "expected a percentage in 0..100");
    c.finish();
    g.checks.push_back(k);
  }
  if (g.checks.empty()) root.fail_key("checks", "expected at least one check");
  if (root.has("same")) g.same = root.get<std::vector<std::string>>("same");
  g.same_frames = root.get<bool>("same_frames", true);
  root.finish();
  return g;
}

json::json_pointer pointer(const std::string& metric) { return json::json_pointer("/" + metric); }

const json* find(const json& doc, const std::string& metric) {
  try {
    const auto p = pointer(metric);
    return doc.contains(p) ? &doc.at(p) : nullptr;
  } catch (const json::exception&) {
    return nullptr;  // a component indexes into a non-container
  }
}

// The value of a metric: a number, or empty for null (undefined: e.g. a class absent from GT).
std::optional<double> metric_value(const json& doc, const std::string& file, const std::string& metric) {
  const json* v = find(doc, metric);
  if (!v) throw InputError(file + ": no metric '" + metric + "' (JSON pointer /" + metric + ")");
  if (v->is_null()) return std::nullopt;
  if (!v->is_number()) throw InputError(file + ": '" + metric + "' is not a number (a " + v->type_name() + ")");
  const double x = v->get<double>();
  if (!std::isfinite(x)) throw InputError(file + ": '" + metric + "' is not finite");
  return x;
}

std::string pct(std::optional<double> v, const char* fmt = "%.2f") {
  if (!v) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, fmt, *v * 100);
  return b;
}

std::string rule_text(const Check& c) {
  std::string r;
  char b[64];
  if (c.max_drop_pp) {
    std::snprintf(b, sizeof b, "drop <= %.2f pp", *c.max_drop_pp);
    r += b;
  }
  if (c.min_pct) {
    std::snprintf(b, sizeof b, "%s>= %.2f %%", r.empty() ? "" : ", ", *c.min_pct);
    r += b;
  }
  return r;
}

CheckOutcome evaluate(const Check& c, const std::string& metric, const json& baseline, const std::string& bfile,
                      const json& result, const std::string& rfile) {
  CheckOutcome o;
  o.metric = metric;
  o.rule = rule_text(c);
  o.baseline = metric_value(baseline, bfile, metric);
  o.result = metric_value(result, rfile, metric);
  if (!o.result) {
    if (o.baseline) {
      o.pass = false;
      o.reason = "undefined in the result, defined in the baseline";
    } else {
      o.reason = "undefined in both";
    }
    return o;
  }
  // Small slack so that a threshold met exactly in percent is not failed by float rounding.
  constexpr double kEps = 1e-9;
  std::vector<std::string> why;
  if (c.max_drop_pp && o.baseline) {
    const double drop_pp = (*o.baseline - *o.result) * 100;
    if (drop_pp > *c.max_drop_pp + kEps) {
      char b[96];
      std::snprintf(b, sizeof b, "dropped %.2f pp (allowed %.2f)", drop_pp, *c.max_drop_pp);
      why.push_back(b);
    }
  }
  if (c.max_drop_pp && !o.baseline) o.reason = "undefined in the baseline: drop not checked";
  if (c.min_pct && *o.result * 100 < *c.min_pct - kEps) {
    char b[96];
    std::snprintf(b, sizeof b, "%.2f %% is below the floor %.2f %%", *o.result * 100, *c.min_pct);
    why.push_back(b);
  }
  if (!why.empty()) {
    o.pass = false;
    o.reason.clear();
    for (size_t i = 0; i < why.size(); ++i) o.reason += (i ? "; " : "") + why[i];
  }
  return o;
}

}  // namespace

GateConfig load_gate_config(const std::filesystem::path& path) { return from_node(ConfigNode::load_file(path)); }

GateConfig parse_gate_config(const std::string& yaml_text, const std::string& source) {
  return from_node(ConfigNode::parse(yaml_text, source));
}

size_t GateOutcome::failed() const {
  size_t n = 0;
  for (const auto& c : checks) n += !c.pass;
  return n;
}

GateOutcome run_gate(const GateConfig& config, const json& baseline, const std::string& baseline_file,
                     const json& result, const std::string& result_file) {
  GateOutcome g;
  g.config_file = config.file;
  g.baseline_file = baseline_file;
  g.result_file = result_file;
  // One shard of an evaluation scores only some frames: it is not comparable with anything.
  for (const auto& [doc, file] : {std::pair<const json*, const std::string*>{&baseline, &baseline_file},
                                  std::pair<const json*, const std::string*>{&result, &result_file}})
    if (doc->is_object() && doc->contains("shard"))
      throw InputError(*file + ": shard: one shard of an evaluation (merge the shards with `hocc merge` first)");

  std::vector<std::string> same = config.same;
  if (config.same_frames) same.insert(same.end(), {"frames/evaluated", "frames/clips"});
  for (const auto& s : same) {
    const json* b = find(baseline, s);
    const json* r = find(result, s);
    if (!b) throw InputError(baseline_file + ": no '" + s + "' to compare (gate config " + config.file + ", same)");
    if (!r) throw InputError(result_file + ": no '" + s + "' to compare (gate config " + config.file + ", same)");
    if (*b != *r) {
      // Name the first leaf that differs, not the whole object.
      const json patch = json::diff(*b, *r);
      const std::string sub = patch.empty() ? "" : patch[0].value("path", "");
      const std::string at = s + sub;
      const json* bv = find(baseline, at);
      const json* rv = find(result, at);
      throw InputError(result_file + " and baseline " + baseline_file + " are not comparable: '" + at + "' differs (" +
                       (rv ? rv->dump().substr(0, 80) : "absent") + " vs " +
                       (bv ? bv->dump().substr(0, 80) : "absent") + ")");
    }
  }

  for (const auto& c : config.checks) {
    const std::string star = "/*";
    if (c.metric == "*" || (c.metric.size() > star.size() && c.metric.compare(c.metric.size() - 2, 2, star) == 0)) {
      const std::string parent = c.metric == "*" ? "" : c.metric.substr(0, c.metric.size() - 2);
      const json* obj = parent.empty() ? &baseline : find(baseline, parent);
      if (!obj || !obj->is_object())
        throw InputError(baseline_file + ": '" + parent + "' is not an object (gate config " + config.file +
                         ", metric " + c.metric + ")");
      // Keys of the pointer must be escaped ('~' -> '~0', '/' -> '~1') to be a pointer component.
      for (auto it = obj->begin(); it != obj->end(); ++it) {
        std::string key = it.key();
        std::string esc;
        for (char ch : key) esc += ch == '~' ? std::string("~0") : ch == '/' ? std::string("~1") : std::string(1, ch);
        g.checks.push_back(
            evaluate(c, parent.empty() ? esc : parent + "/" + esc, baseline, baseline_file, result, result_file));
      }
    } else {
      g.checks.push_back(evaluate(c, c.metric, baseline, baseline_file, result, result_file));
    }
  }
  g.pass = g.failed() == 0;
  return g;
}

nlohmann::json GateOutcome::to_json() const {
  json checks_j = json::array();
  for (const auto& c : checks) {
    json j;
    j["metric"] = c.metric;
    j["baseline"] = c.baseline ? json(*c.baseline) : json(nullptr);
    j["result"] = c.result ? json(*c.result) : json(nullptr);
    j["delta_pp"] = (c.baseline && c.result) ? json((*c.result - *c.baseline) * 100) : json(nullptr);
    j["rule"] = c.rule;
    j["pass"] = c.pass;
    if (!c.reason.empty()) j["reason"] = c.reason;
    checks_j.push_back(j);
  }
  return {{"format", "hocc-gate/1"},   {"pass", pass},          {"failed", failed()}, {"config", config_file},
          {"baseline", baseline_file}, {"result", result_file}, {"checks", checks_j}};
}

std::string GateOutcome::format_table() const {
  size_t w = 6, wr = 4;
  for (const auto& c : checks) {
    w = std::max(w, c.metric.size());
    wr = std::max(wr, c.rule.size());
  }
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %9s %9s %8s  rule\n", int(w), "metric", "baseline", "result", "delta");
  o << line;
  for (const auto& c : checks) {
    std::string delta = "n/a";
    if (c.baseline && c.result) {
      char b[32];
      std::snprintf(b, sizeof b, "%+.2f", (*c.result - *c.baseline) * 100);
      delta = b;
    }
    std::snprintf(line, sizeof line, "%-*s %9s %9s %8s  %-*s  %s", int(w), c.metric.c_str(), pct(c.baseline).c_str(),
                  pct(c.result).c_str(), delta.c_str(), int(wr), c.rule.c_str(), c.pass ? "pass" : "FAIL");
    o << line;
    if (!c.reason.empty()) o << "  (" << c.reason << ")";
    o << "\n";
  }
  if (pass) o << "gate: PASS (" << checks.size() << " checks; values in %, delta in percentage points)\n";
  else
    o << "gate: FAIL (" << failed() << " of " << checks.size() << " checks; " << result_file << " vs baseline "
      << baseline_file << ")\n";
  return o.str();
}

}  // namespace hocc::gate
