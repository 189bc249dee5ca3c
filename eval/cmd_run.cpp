// hocc run --config EXPERIMENT.yaml: the whole loop (simulate, annotate, train, predict, eval,
// gate, report) as a chain of hocc subcommands, each cached by a hash of its inputs.
//
// Each stage runs this same binary as a child process with the stage's documented CLI, so a stage
// here is exactly what a user can run by hand. A stage's output lives in out_dir/<stage>-<hash>,
// where the hash covers the stage's options, the text of the config files it reads and the hashes
// of the stages it depends on; a finished stage leaves a `.done` marker and is skipped next time.
// Stages whose subcommand is not part of this build are reported and end the chain. A failed gate
// (exit 1: a metric regressed) does not end it: the report is still written, showing the gate, and
// `hocc run` exits with status 1 after printing the report's path.
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/classset.h"
#include "core/config.h"
#include "core/error.h"
#include "eval/commands.h"

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {

std::string fnv1a_hex(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  std::ostringstream o;
  o << std::hex << std::setw(16) << std::setfill('0') << h;
  return o.str().substr(0, 12);
}

fs::path self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the hocc executable (/proc/self/exe)");
  // Rebuilt while this run goes on: the kernel marks the old file deleted; run the new one.
  const std::string s = p.string(), del = " (deleted)";
  if (s.size() > del.size() && s.compare(s.size() - del.size(), del.size(), del) == 0)
    p = s.substr(0, s.size() - del.size());
  return p;
}

// Identity of this hocc build: a 64-bit FNV-1a over the executable's bytes (8 at a time), hex.
// Stage outputs record it, so that a stage made by another build (other code) is not reused.
const std::string& build_id() {
  static const std::string id = [] {
    std::ifstream f(self_exe(), std::ios::binary);
    if (!f) throw std::runtime_error("cannot read the hocc executable to identify the build");
    uint64_t h = 1469598103934665603ull;
    std::vector<char> buf(size_t(1) << 20);
    while (f) {
      f.read(buf.data(), std::streamsize(buf.size()));
      const size_t n = size_t(f.gcount());
      size_t i = 0;
      for (; i + 8 <= n; i += 8) {
        uint64_t w;
        std::memcpy(&w, buf.data() + i, 8);
        h = (h ^ w) * 1099511628211ull;
      }
      for (; i < n; ++i) h = (h ^ uint8_t(buf[i])) * 1099511628211ull;
    }
    std::ostringstream o;
    o << std::hex << std::setw(16) << std::setfill('0') << h;
    return o.str();
  }();
  return id;
}

// Runs `hocc args...`; returns the exit status.
int run_child(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  const std::string exe = self_exe().string();
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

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

nlohmann::json read_json_or_null(const fs::path& p) {
  if (!fs::exists(p)) return nullptr;
  try {
    return nlohmann::json::parse(read_file(p));
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

struct Stage {
  std::string name;               // "train", or "train[lidar_only]" in a multi-model experiment
  std::string kind;               // the subcommand
  std::vector<std::string> args;  // with the output path filled in
  fs::path out;                   // folder or file the stage produces
  std::string hash;
};

// One model of the experiment: a `train` stage, or an entry of `models:`.
struct ModelRun {
  std::string name;
  std::string config;       // the file `hocc train` reads (the generated one when there is an override)
  std::string base_config;  // the file the experiment names
  std::string config_text;  // what `config` holds (written there after planning, when generated)
  bool generated = false;
  bool main = true;
  nlohmann::json settings = nlohmann::json::object();
  fs::path run_dir, pred_dir, result;
  std::string eval_hash;
};

// Recursively overlays `over` on `base` (maps merge key by key; scalars and lists replace).
YAML::Node overlay(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    out[k] = out[k] ? overlay(out[k], it->second) : YAML::Clone(it->second);
  }
  return out;
}

// The leaves of an override as settings ("network.modality": "lidar"), for the ablation tables.
void flatten(const YAML::Node& n, const std::string& prefix, nlohmann::json* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      flatten(it->second, prefix.empty() ? it->first.as<std::string>() : prefix + "." + it->first.as<std::string>(), out);
  } else if (n.IsScalar()) {
    const std::string v = n.as<std::string>();
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (!v.empty() && end && *end == '\0') (*out)[prefix] = d;
    else if (v == "true" || v == "false") (*out)[prefix] = v == "true";
    else (*out)[prefix] = v;
  } else {
    (*out)[prefix] = YAML::Dump(n);
  }
}

// The report manifest (docs/REPORT.md) of one experiment: its runs, ablations, dataset, fidelity,
// gate, provenance.
nlohmann::json make_manifest(const std::string& name, const std::string& exp_config, const std::string& data_config,
                             const std::vector<ModelRun>& models, const nlohmann::json& ablations,
                             const fs::path& dataset, const fs::path& fidelity, const fs::path& gate,
                             const nlohmann::json& timings) {
  using nlohmann::json;
  auto abs = [](const fs::path& p) { return fs::absolute(p).lexically_normal().string(); };
  json m;
  m["format"] = "hocc-report-manifest/1";
  m["title"] = "hocc experiment '" + name + "'";
  m["description"] = "Simulated humanoid-rig data, occupancy ground truth from the annotation pipeline, the "
                     "model" + std::string(models.size() > 1 ? "s" : "") +
                     " trained and evaluated by `hocc run --config " + exp_config + "`.";
  json runs = json::array();
  std::string first_with_predictions;
  for (const ModelRun& mr : models) {
    if (mr.result.empty() || !fs::exists(mr.result)) continue;
    json r;
    r["name"] = mr.name;
    r["result"] = abs(mr.result);
    r["main"] = mr.main;
    if (!mr.settings.empty()) r["settings"] = mr.settings;
    r["config"] = abs(mr.config);
    const ConfigNode mc = ConfigNode::load_file(mr.config);
    const std::string model = mc.get<std::string>("model", "model");
    // Display names of the registered models.
    r["method"] = model == "humanoidocc" ? "HumanoidOcc" : model == "bevdet" ? "BEVDet4D" : model;
    if (mc.has("seed")) r["seed"] = mc.get<int>("seed");
    if (mc.has("network")) {
      const ConfigNode net = mc.child("network");
      const std::string mod = net.get<std::string>("modality", "both");
      r["modality"] = mod == "both" ? "camera+lidar" : mod;
      if (net.has("past_frames")) r["frames"] = net.get<int>("past_frames") + 1;
    }
    const json tj = read_json_or_null(mr.run_dir / "train.json");
    if (tj.is_object()) {
      for (const char* k : {"params", "parameters", "num_params"})
        if (tj.contains(k) && tj[k].is_number()) r["params_m"] = tj[k].get<double>() / 1e6;
    }
    if (fs::exists(mr.run_dir / "loss.csv")) r["loss_log"] = abs(mr.run_dir / "loss.csv");
    if (fs::exists(mr.run_dir / "metrics.csv")) r["val_log"] = abs(mr.run_dir / "metrics.csv");
    if (tj.is_object() && tj.contains("learned") && tj["learned"] == false) r["reference"] = true;
    if (fs::exists(mr.pred_dir)) {
      r["predictions"] = abs(mr.pred_dir);
      if (first_with_predictions.empty()) first_with_predictions = mr.name;
    }
    json t = json::object();
    for (const char* st : {"train", "predict", "eval"}) {
      const std::string key = models.size() > 1 ? std::string(st) + "[" + mr.name + "]" : std::string(st);
      if (timings.contains(key)) t[st] = timings[key]["seconds"];
    }
    r["timings_s"] = t;
    runs.push_back(r);
  }
  m["runs"] = runs;
  // Only ablations whose runs all finished (a build without the runner has none).
  json abl = json::array();
  for (const auto& a : ablations) {
    bool ok = true;
    for (const auto& rn : a["runs"]) {
      bool found = false;
      for (const auto& r : runs) found = found || r["name"] == rn;
      ok = ok && found;
    }
    if (ok) abl.push_back(a);
  }
  if (!abl.empty()) m["ablations"] = abl;
  if (!dataset.empty()) m["dataset"] = {{"path", abs(dataset)}, {"split", "val"}, {"max_frames", 200}};
  if (!fidelity.empty() && fs::exists(fidelity)) m["fidelity"] = abs(fidelity);
  if (!gate.empty() && fs::exists(gate)) m["gate"] = abs(gate);
  if (!first_with_predictions.empty())
    m["gallery"] = {{"run", first_with_predictions}, {"view", "chase"}, {"max_frames", 3}, {"animate", true}};
  json prov;
  const std::string src = (config_dir() / "..").lexically_normal().string();
  const std::string commit = shell_line("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  if (!commit.empty()) prov["git_commit"] = commit;
  prov["machine"] = shell_line("uname -srm") + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
                    shell_line("awk '/MemTotal/ {printf \"%.0f GB\", $2/1048576}' /proc/meminfo");
  prov["command"] = "hocc run --config " + exp_config;
  prov["profile"] = name;
  json configs = json::array({abs(exp_config)});
  if (!data_config.empty()) configs.push_back(abs(data_config));
  for (const ModelRun& mr : models) {
    const std::string c = abs(mr.config);
    if (std::find(configs.begin(), configs.end(), json(c)) == configs.end()) configs.push_back(c);
  }
  prov["configs"] = configs;
  json st = json::object();
  for (auto it = timings.begin(); it != timings.end(); ++it) st[it.key()] = it.value()["seconds"];
  prov["timings_s"] = st;
  if (!data_config.empty()) {
    const ConfigNode dc = ConfigNode::load_file(data_config);
    if (dc.has("seed")) prov["seed"] = dc.get<long long>("seed");
  }
  m["provenance"] = prov;
  return m;
}

bool valid_run_name(const std::string& n) {
  if (n.empty() || n.size() > 64) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

void register_run(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("run", "Run an experiment end to end (simulate, annotate, train, predict, eval, gate, report), "
                                        "reusing cached stages");
  struct Opts {
    std::string config;
    std::string out_dir;
    bool force = false;
    bool reuse_stale = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Experiment YAML (configs/experiments/*.yaml)")->required();
  cmd->add_flag("--force", o->force, "Re-run every stage even when its cached output exists");
  cmd->add_flag("--reuse-stale-cache", o->reuse_stale,
                "Reuse cached stages made by another hocc build (by default they are re-run: other code may give other output)");
  cmd->add_option("--out-dir", o->out_dir, "Override the experiment's out_dir");
  CLI::App* root = &app;
  cmd->callback([o, &ctx, root]() {
    const ConfigNode cfg = ConfigNode::load_file(o->config);
    const std::string name = cfg.get<std::string>("name");
    const std::string configured_out = cfg.get<std::string>("out_dir", "out/" + name);
    const fs::path out_dir = o->out_dir.empty() ? configured_out : o->out_dir;
    const ConfigNode stages = cfg.child("stages");
    auto read_text = [&](const std::string& p, const ConfigNode& node, const std::string& key) {
      if (!fs::exists(p)) node.fail_key(key, "file '" + p + "' not found");
      return read_file(p);
    };
    auto has_cmd = [&](const std::string& sub) {
      for (const auto* s : root->get_subcommands({})) if (s->get_name() == sub) return true;
      return false;
    };

    const std::vector<std::string> known = {"simulate", "annotate", "train", "models", "predict", "eval", "gate", "report"};
    for (const auto& k : stages.keys())
      if (std::find(known.begin(), known.end(), k) == known.end())
        stages.fail_key(k, "unknown stage (stages: simulate, annotate, train or models, predict, eval, gate, report)");
    if (stages.has("train") && stages.has("models"))
      stages.fail_key("models", "give either one `train` stage or a `models` list, not both");

    std::vector<Stage> plan;
    std::string upstream = "hocc-0.1.0";
    fs::path dataset, fidelity, gate, manifest;
    std::string data_config;

    if (stages.has("simulate")) {
      const ConfigNode s = stages.child("simulate");
      const std::string c = s.get<std::string>("config");
      Stage g{"simulate", "simulate", {}, {}, fnv1a_hex(upstream + "|simulate" + read_text(c, s, "config"))};
      g.out = out_dir / ("data-" + g.hash);
      g.args = {"simulate", "--config", c, "--out", g.out.string()};
      data_config = c;
      dataset = g.out;
      s.finish();
      upstream = g.hash;
      plan.push_back(g);
    }
    if (stages.has("annotate")) {
      const ConfigNode s = stages.child("annotate");
      if (dataset.empty()) s.fail("the annotate stage needs a simulate stage before it");
      const std::string poses = s.get<std::string>("poses", "gt");
      const bool fid = s.get<bool>("fidelity", false);
      const int fid_stride = s.get<int>("fidelity_stride", 6);
      if (fid_stride < 1) s.fail_key("fidelity_stride", "expected a positive frame stride");
      Stage g{"annotate", "annotate", {}, {},
              fnv1a_hex(upstream + "|annotate" + poses + (fid ? "+fidelity/" + std::to_string(fid_stride) : ""))};
      g.out = dataset / (".annotate-" + g.hash);
      g.args = {"annotate", "--data", dataset.string(), "--poses", poses};
      if (fid) {
        fidelity = out_dir / ("fidelity-" + g.hash + ".json");
        g.args.insert(g.args.end(), {"--fidelity", fidelity.string(), "--fidelity-stride", std::to_string(fid_stride)});
      }
      s.finish();
      upstream = g.hash;
      plan.push_back(g);
    }
    const std::string data_hash = upstream;

    // The models: one `train` stage (run name = the config's stem), or `models:` entries with an
    // optional override of the base config written to out_dir/configs/ (docs/EXPERIMENTS.md).
    std::vector<ModelRun> models;
    std::vector<int> max_steps;
    auto add_model = [&](const ConfigNode& s, ModelRun mr) {
      const int steps = s.get<int>("max_steps", 0);  // 0: as the model config's train section says
      if (steps < 0) s.fail_key("max_steps", "expected a number of steps >= 0");
      for (const auto& other : models)
        if (other.name == mr.name) s.fail_key("name", "run name '" + mr.name + "' is used twice");
      models.push_back(mr);
      max_steps.push_back(steps);
    };
    if (stages.has("train")) {
      const ConfigNode s = stages.child("train");
      ModelRun mr;
      mr.base_config = mr.config = s.get<std::string>("config");
      mr.config_text = read_text(mr.config, s, "config");
      mr.name = fs::path(mr.config).stem().string();
      add_model(s, mr);
      s.finish();
    } else if (stages.has("models")) {
      const std::vector<ConfigNode> list = stages.list("models");
      if (list.empty()) stages.fail_key("models", "expected at least one model");
      for (const ConfigNode& s : list) {
        ModelRun mr;
        mr.name = s.get<std::string>("name");
        if (!valid_run_name(mr.name)) s.fail_key("name", "expected 1-64 letters, digits, '_' or '-'");
        mr.base_config = mr.config = s.get<std::string>("config");
        const std::string base_text = read_text(mr.config, s, "config");
        mr.main = s.get<bool>("main", true);
        if (s.has("override")) {
          const ConfigNode ov = s.child("override");
          if (!ov.yaml().IsMap()) ov.fail("expected a map of the model config's keys to replace");
          YAML::Node base;
          try {
            base = YAML::Load(base_text);
          } catch (const YAML::Exception& e) {
            s.fail_key("config", "'" + mr.config + "' is not valid YAML: " + e.what());
          }
          YAML::Emitter em;
          em << overlay(base, ov.yaml());
          const std::string text = "# " + mr.base_config + " with the override of run '" + mr.name + "' in " +
                                   o->config + " (hocc run)\n" + std::string(em.c_str()) + "\n";
          // The model config's own reader checks the override's keys when `hocc train` loads it.
          mr.config = (out_dir / "configs" / (mr.name + "-" + fnv1a_hex(text) + ".yaml")).string();
          mr.config_text = text;
          mr.generated = true;
          flatten(ov.yaml(), "", &mr.settings);
        } else {
          mr.config_text = base_text;
        }
        if (s.has("settings")) {
          const ConfigNode st = s.child("settings");
          if (!st.yaml().IsMap()) st.fail("expected a map of setting names to values (ablation variables)");
          for (const auto& k : st.keys()) flatten(st.yaml()[k], k, &mr.settings);
        }
        add_model(s, mr);
        s.finish();
      }
    }
    const bool multi = models.size() > 1;
    auto stage_name = [&](const char* st, const ModelRun& mr) {
      return multi ? std::string(st) + "[" + mr.name + "]" : std::string(st);
    };

    std::string pred_split = "val", preset = "humanoid";
    bool has_predict = false, has_eval = false;
    if (stages.has("predict")) {
      const ConfigNode s = stages.child("predict");
      pred_split = s.get<std::string>("split", "val");
      s.finish();
      has_predict = true;
    }
    if (stages.has("eval")) {
      const ConfigNode s = stages.child("eval");
      preset = s.get<std::string>("preset", "humanoid");
      s.finish();
      has_eval = true;
    }
    if (!models.empty() && dataset.empty()) stages.fail("training needs a simulate stage (the dataset)");
    if (has_predict && models.empty()) stages.fail_key("predict", "the predict stage needs a train stage or models");
    if (has_eval && !has_predict) stages.fail_key("eval", "the eval stage needs a predict stage");
    for (size_t i = 0; i < models.size(); ++i) {
      ModelRun& mr = models[i];
      Stage t{stage_name("train", mr), "train", {}, {},
              fnv1a_hex(data_hash + "|train" + mr.config_text + "|steps=" + std::to_string(max_steps[i]))};
      t.out = out_dir / ("run-" + t.hash);
      t.args = {"train", "--config", mr.config, "--data", dataset.string(), "--out", t.out.string()};
      if (max_steps[i] > 0) t.args.insert(t.args.end(), {"--max-steps", std::to_string(max_steps[i])});
      mr.run_dir = t.out;
      plan.push_back(t);
      if (!has_predict) continue;
      Stage p{stage_name("predict", mr), "predict", {}, {}, fnv1a_hex(t.hash + "|predict" + pred_split)};
      p.out = out_dir / ("pred-" + p.hash);
      p.args = {"predict", "--run", mr.run_dir.string(), "--data", dataset.string(), "--split", pred_split, "--out",
                p.out.string()};
      mr.pred_dir = p.out;
      plan.push_back(p);
      if (!has_eval) continue;
      Stage e{stage_name("eval", mr), "eval", {}, {}, fnv1a_hex(p.hash + "|eval" + preset)};
      e.out = out_dir / ("result-" + e.hash + ".json");
      e.args = {"eval", "--gt", dataset.string(), "--pred", mr.pred_dir.string(), "--split", pred_split, "--preset",
                preset, "--out", e.out.string()};
      mr.result = e.out;
      mr.eval_hash = e.hash;
      plan.push_back(e);
    }

    std::string report_key = data_hash;
    for (const auto& mr : models) report_key += "|" + mr.name + ":" + (mr.eval_hash.empty() ? mr.config : mr.eval_hash);
    if (stages.has("gate")) {
      const ConfigNode s = stages.child("gate");
      if (!has_eval) s.fail("the gate stage needs an eval stage before it");
      const std::string c = s.get<std::string>("config");
      const std::string b = s.get<std::string>("baseline");
      const ModelRun* gated = nullptr;
      if (s.has("run")) {
        const std::string rn = s.get<std::string>("run");
        for (const auto& mr : models) if (mr.name == rn) gated = &mr;
        if (!gated) s.fail_key("run", "'" + rn + "' is not the name of a model of this experiment");
      } else {
        for (const auto& mr : models) if (!gated && mr.main) gated = &mr;
        if (!gated) gated = &models.front();
      }
      Stage g{"gate", "gate", {}, {},
              fnv1a_hex(gated->eval_hash + "|gate" + read_text(c, s, "config") + "|" + read_text(b, s, "baseline"))};
      g.out = out_dir / ("gate-" + g.hash + ".json");
      g.args = {"gate", "--result", gated->result.string(), "--baseline", b, "--config", c, "--out", g.out.string()};
      gate = g.out;  // the report's hash follows this one: the report shows the gate's outcome
      report_key += "|gate:" + g.hash;
      s.finish();
      plan.push_back(g);
    }

    // Ablations of the report (docs/REPORT.md): checked here so that a typo fails before training.
    nlohmann::json ablations = nlohmann::json::array();
    if (cfg.has("ablations")) {
      for (const ConfigNode& a : cfg.list("ablations")) {
        nlohmann::json j;
        j["name"] = a.get<std::string>("name");
        j["title"] = a.get<std::string>("title", j["name"].get<std::string>());
        j["variable"] = a.get<std::string>("variable");
        const auto runs = a.get<std::vector<std::string>>("runs");
        if (runs.empty()) a.fail_key("runs", "expected the names of the runs compared");
        for (const auto& rn : runs) {
          bool found = false;
          for (const auto& mr : models) found = found || mr.name == rn;
          if (!found) a.fail_key("runs", "'" + rn + "' is not the name of a model of this experiment");
        }
        j["runs"] = runs;
        a.finish();
        ablations.push_back(j);
      }
      report_key += "|ablations:" + ablations.dump();
    }
    if (stages.has("report")) {
      const ConfigNode s = stages.child("report");
      Stage g{"report", "report", {}, {}, fnv1a_hex(report_key + "|report")};
      g.out = out_dir / ("report-" + g.hash);
      manifest = out_dir / ("manifest-" + g.hash + ".json");
      g.args = {"report", "--results", manifest.string(), "--out", g.out.string(), "--force"};
      s.finish();
      plan.push_back(g);
    }
    stages.finish();
    cfg.finish();

    fs::create_directories(out_dir);
    for (const auto& mr : models)
      if (mr.generated && (!fs::exists(mr.config) || read_file(mr.config) != mr.config_text))
        write_file_atomically(mr.config, mr.config_text);
    nlohmann::json timings = nlohmann::json::object();
    fs::path last_output;
    bool gate_failed = false;
    for (const auto& g : plan) {
      const fs::path marker = g.out.extension() == ".json" ? fs::path(g.out.string() + ".done")
                                                           : (g.kind == "annotate" ? g.out : g.out / ".done");
      if (!has_cmd(g.kind)) {
        std::fprintf(stderr, "hocc run: stage '%s' is not part of this build; stopping after the stages before it\n",
                     g.name.c_str());
        break;
      }
      const nlohmann::json done = fs::exists(marker) ? read_json_or_null(marker) : nlohmann::json();
      const bool same_build = done.is_object() && done.value("build", "") == build_id();
      if (!o->force && fs::exists(marker) && !same_build && !o->reuse_stale)
        std::fprintf(stderr, "hocc run: %-8s made by another hocc build: running it again (--reuse-stale-cache keeps it)\n",
                     g.name.c_str());
      if (!o->force && fs::exists(marker) && (same_build || o->reuse_stale)) {
        std::fprintf(stderr, "hocc run: %-8s cached (%s)\n", g.name.c_str(), g.out.c_str());
        // The time it took when it ran (the marker keeps it), so the report's timings stay whole.
        if (done.is_object() && done.contains("seconds") && done["seconds"].is_number())
          timings[g.name] = {{"seconds", done["seconds"]}, {"output", g.out.string()}, {"hash", g.hash}, {"cached", true}};
        last_output = g.out;
        continue;
      }
      std::fprintf(stderr, "hocc run: %-8s running: hocc", g.name.c_str());
      for (const auto& a : g.args) std::fprintf(stderr, " %s", a.c_str());
      std::fprintf(stderr, "\n");
      if (g.kind != "annotate" && fs::exists(g.out)) fs::remove_all(g.out);
      if (g.kind == "report") {
        write_file_atomically(manifest, make_manifest(name, o->config, data_config, models, ablations, dataset,
                                                      fidelity, gate, timings)
                                                .dump(1) + "\n");
      }
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = run_child(g.args);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (g.kind == "gate" && rc == 1) {
        // A regression, not an error: no .done marker (the gate runs again next time), the
        // report still shows it.
        std::fprintf(stderr, "hocc run: gate     FAILED in %.1f s (%s)\n", secs, g.out.c_str());
        gate_failed = true;
        last_output = g.out;
        continue;
      }
      if (rc != 0) {
        std::fprintf(stderr, "hocc run: stage '%s' failed with exit status %d\n", g.name.c_str(), rc);
        ctx.exit_code = rc;
        return;
      }
      timings[g.name] = {{"seconds", secs}, {"output", g.out.string()}, {"hash", g.hash}};
      write_file_atomically(marker, nlohmann::json({{"stage", g.name}, {"seconds", secs}, {"build", build_id()}}).dump() + "\n");
      write_file_atomically(out_dir / "timings.json", timings.dump(1) + "\n");  // read by the report stage
      std::fprintf(stderr, "hocc run: %-8s done in %.1f s\n", g.name.c_str(), secs);
      last_output = g.out;
    }
    write_file_atomically(out_dir / "timings.json", timings.dump(1) + "\n");
    if (last_output.empty()) throw InputError(o->config + ": no stage could run in this build");
    const fs::path report_index = last_output / "index.html";
    std::printf("%s\n", fs::absolute(fs::exists(report_index) ? report_index : last_output).c_str());
    if (gate_failed) ctx.exit_code = 1;
  });
}

}  // namespace hocc::cli
