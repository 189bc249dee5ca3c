// The report manifest (manifest.h).
#include "eval/experiment/manifest.h"

#include <algorithm>
#include <cstdio>
#include <thread>

#include "core/atomic_file.h"
#include "core/classset.h"
#include "core/config.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace hocc::experiment {

namespace {

// The first line of a shell command's output ("" when it fails): provenance only.
std::string shell_line(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string abs_path(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

// One model's entry of `runs`.
json run_entry(const PlannedModel& mr, bool multi, const json& timings) {
  json r;
  r["name"] = mr.name;
  r["result"] = abs_path(mr.result);
  r["main"] = mr.main;
  if (!mr.settings.empty()) r["settings"] = mr.settings;
  if (!mr.init_from.empty()) r["init_from"] = mr.init_from;  // the `pretrain:` entry it started from
  r["config"] = abs_path(mr.config);
  // Display name and sensors as the training runner wrote them from the model registry; the
  // config's own names until the model is trained.
  const json tj = read_json_or_null(mr.run_dir / "train.json");
  const ConfigNode mc = ConfigNode::load_file(mr.config);
  r["method"] =
      tj.is_object() && tj.contains("method") ? tj["method"].get<std::string>() : mc.get<std::string>("model", "model");
  if (mc.has("seed")) r["seed"] = mc.get<int>("seed");
  if (tj.is_object() && tj.contains("modality")) r["modality"] = tj["modality"];
  if (mc.has("network")) {
    const ConfigNode net = mc.child("network");
    if (!r.contains("modality")) {
      const std::string mod = net.get<std::string>("modality", "both");
      r["modality"] = mod == "both" ? "camera+lidar" : mod;
    }
    if (net.has("past_frames")) r["frames"] = net.get<int>("past_frames") + 1;
  }
  if (tj.is_object()) {
    for (const char* k : {"params", "parameters", "num_params"})
      if (tj.contains(k) && tj[k].is_number()) r["params_m"] = tj[k].get<double>() / 1e6;
  }
  if (fs::exists(mr.run_dir / "loss.csv")) r["loss_log"] = abs_path(mr.run_dir / "loss.csv");
  if (fs::exists(mr.run_dir / "metrics.csv")) r["val_log"] = abs_path(mr.run_dir / "metrics.csv");
  if (tj.is_object() && tj.contains("learned") && tj["learned"] == false) r["reference"] = true;
  if (fs::exists(mr.pred_dir)) r["predictions"] = abs_path(mr.pred_dir);
  json t = json::object();
  for (const char* st : {"train", "predict", "eval"}) {
    const std::string key = multi ? std::string(st) + "[" + mr.name + "]" : std::string(st);
    // A sharded evaluation is its shards and their merge.
    double secs = 0;
    bool found = false;
    for (const auto& [name, v] : timings.items())
      if ((name == key || name.rfind(key + ".shard", 0) == 0) && v.contains("seconds")) {
        secs += v["seconds"].get<double>();
        found = true;
      }
    if (found) t[st] = secs;
  }
  r["timings_s"] = t;
  return r;
}

json provenance(const Plan& plan, const json& timings) {
  json prov;
  const std::string src = (config_dir() / "..").lexically_normal().string();
  const std::string commit = shell_line("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  if (!commit.empty()) prov["git_commit"] = commit;
  prov["machine"] = shell_line("uname -srm") + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
                    shell_line("awk '/MemTotal/ {printf \"%.0f GB\", $2/1048576}' /proc/meminfo");
  prov["command"] = "hocc run --config " + plan.experiment;
  prov["profile"] = plan.name;
  json configs = json::array({abs_path(plan.experiment)});
  if (!plan.data_config.empty()) configs.push_back(abs_path(plan.data_config));
  for (const PlannedModel& mr : plan.models) {
    const std::string c = abs_path(mr.config);
    if (std::find(configs.begin(), configs.end(), json(c)) == configs.end()) configs.push_back(c);
  }
  prov["configs"] = configs;
  json st = json::object();
  for (auto it = timings.begin(); it != timings.end(); ++it) st[it.key()] = it.value()["seconds"];
  prov["timings_s"] = st;
  if (!plan.data_config.empty()) {
    const ConfigNode dc = ConfigNode::load_file(plan.data_config);
    if (dc.has("seed")) prov["seed"] = dc.get<long long>("seed");
  }
  return prov;
}

}  // namespace

json read_json_or_null(const fs::path& p) {
  if (!fs::exists(p)) return nullptr;
  try {
    return json::parse(read_file(p));
  } catch (const json::exception&) {
    return nullptr;
  }
}

json make_manifest(const Plan& plan, const json& timings) {
  json m;
  m["format"] = "hocc-report-manifest/1";
  m["title"] = "hocc experiment '" + plan.name + "'";
  m["description"] =
      "Simulated humanoid-rig data, occupancy ground truth from the annotation pipeline, the "
      "model" +
      std::string(plan.models.size() > 1 ? "s" : "") + " trained and evaluated by `hocc run --config " +
      plan.experiment + "`.";
  json runs = json::array();
  std::string first_with_predictions;
  std::vector<std::string> groups;
  for (const PlannedModel& mr : plan.models) {
    // One entry per model of the experiment: its first seed's run, with every seed's result
    // under seed_results when `seeds:` trained it more than once.
    if (std::find(groups.begin(), groups.end(), mr.group) != groups.end()) continue;
    groups.push_back(mr.group);
    if (mr.result.empty() || !fs::exists(mr.result)) continue;
    json r = run_entry(mr, plan.models.size() > 1, timings);
    r["name"] = mr.group;
    json seeds = json::array();
    for (const PlannedModel& v : plan.models)
      if (v.group == mr.group && v.seed >= 0 && fs::exists(v.result))
        seeds.push_back({{"seed", v.seed}, {"name", v.name}, {"result", abs_path(v.result)}});
    if (seeds.size() > 1) r["seed_results"] = seeds;
    runs.push_back(r);
    if (first_with_predictions.empty() && fs::exists(mr.pred_dir)) first_with_predictions = mr.group;
  }
  m["runs"] = runs;
  // Only ablations whose runs all finished (a build without the runner has none).
  json abl = json::array();
  for (const auto& a : plan.ablations) {
    bool ok = true;
    for (const auto& rn : a["runs"]) {
      bool found = false;
      for (const auto& r : runs) found = found || r["name"] == rn;
      ok = ok && found;
    }
    if (ok) abl.push_back(a);
  }
  if (!abl.empty()) m["ablations"] = abl;
  // Findings whose two runs finished; the report checks them.
  json fnd = json::array();
  for (const auto& f : plan.findings) {
    size_t found = 0;
    for (const auto& r : runs) found += r["name"] == f["better"] || r["name"] == f["worse"];
    if (found == 2) fnd.push_back(f);
  }
  if (!fnd.empty()) m["findings"] = fnd;
  if (!plan.dataset.empty()) m["dataset"] = {{"path", abs_path(plan.dataset)}, {"split", "val"}, {"max_frames", 200}};
  if (!plan.fidelity.empty() && fs::exists(plan.fidelity)) m["fidelity"] = abs_path(plan.fidelity);
  if (!plan.gate.empty() && fs::exists(plan.gate)) m["gate"] = abs_path(plan.gate);
  if (!first_with_predictions.empty())
    m["gallery"] = {{"run", first_with_predictions}, {"view", "chase"}, {"max_frames", 3}, {"animate", true}};
  m["provenance"] = provenance(plan, timings);
  return m;
}

void write_manifest(const Plan& plan, const json& timings) {
  write_file_atomically(plan.manifest, make_manifest(plan, timings).dump(1) + "\n");
}

}  // namespace hocc::experiment
