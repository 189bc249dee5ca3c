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

#include <chrono>
#include <cstdio>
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
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the hocc executable (/proc/self/exe)");
  return p;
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
  std::string name;
  std::vector<std::string> args;  // with the output path filled in
  fs::path out;                   // folder or file the stage produces
  std::string hash;
};

// The report manifest (docs/REPORT.md) of one experiment: its run, dataset, fidelity, provenance.
nlohmann::json make_manifest(const std::string& name, const std::string& exp_config, const std::string& data_config,
                             const std::string& model_config, const fs::path& dataset, const fs::path& run_dir,
                             const fs::path& pred_dir, const fs::path& result, const fs::path& fidelity,
                             const fs::path& gate, const nlohmann::json& timings) {
  using nlohmann::json;
  auto abs = [](const fs::path& p) { return fs::absolute(p).lexically_normal().string(); };
  json m;
  m["format"] = "hocc-report-manifest/1";
  m["title"] = "hocc experiment '" + name + "'";
  m["description"] = "Simulated humanoid-rig data, occupancy ground truth from the annotation pipeline, the "
                     "model trained and evaluated by `hocc run --config " + exp_config + "`.";
  json runs = json::array();
  if (!result.empty() && fs::exists(result)) {
    json r;
    r["name"] = model_config.empty() ? "model" : fs::path(model_config).stem().string();
    r["result"] = abs(result);
    r["main"] = true;
    if (!model_config.empty()) {
      r["config"] = abs(model_config);
      const ConfigNode mc = ConfigNode::load_file(model_config);
      const std::string model = mc.get<std::string>("model", "model");
      r["method"] = model == "humanoidocc" ? "HumanoidOcc" : model;
      if (mc.has("seed")) r["seed"] = mc.get<int>("seed");
      if (mc.has("network")) {
        const ConfigNode net = mc.child("network");
        const std::string mod = net.get<std::string>("modality", "both");
        r["modality"] = mod == "both" ? "camera+lidar" : mod;
        if (net.has("past_frames")) r["frames"] = net.get<int>("past_frames") + 1;
      }
    }
    const json tj = read_json_or_null(run_dir / "train.json");
    if (tj.is_object()) {
      for (const char* k : {"params", "parameters", "num_params"})
        if (tj.contains(k) && tj[k].is_number()) r["params_m"] = tj[k].get<double>() / 1e6;
    }
    if (fs::exists(run_dir / "loss.csv")) r["loss_log"] = abs(run_dir / "loss.csv");
    if (fs::exists(pred_dir)) r["predictions"] = abs(pred_dir);
    json t = json::object();
    for (const char* st : {"train", "predict", "eval"})
      if (timings.contains(st)) t[st] = timings[st]["seconds"];
    r["timings_s"] = t;
    runs.push_back(r);
  }
  m["runs"] = runs;
  if (!dataset.empty()) m["dataset"] = {{"path", abs(dataset)}, {"split", "val"}, {"max_frames", 200}};
  if (!fidelity.empty() && fs::exists(fidelity)) m["fidelity"] = abs(fidelity);
  if (!gate.empty() && fs::exists(gate)) m["gate"] = abs(gate);
  if (!runs.empty() && runs[0].contains("predictions"))
    m["gallery"] = {{"run", runs[0]["name"]}, {"view", "chase"}, {"max_frames", 3}, {"animate", true}};
  json prov;
  const std::string src = (config_dir() / "..").lexically_normal().string();
  const std::string commit = shell_line("git -C '" + src + "' rev-parse HEAD 2>/dev/null");
  if (!commit.empty()) prov["git_commit"] = commit;
  prov["machine"] = shell_line("uname -srm") + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
                    shell_line("awk '/MemTotal/ {printf \"%.0f GB\", $2/1048576}' /proc/meminfo");
  prov["command"] = "hocc run --config " + exp_config;
  prov["profile"] = name;
  json configs = json::array({abs(exp_config)});
  for (const auto& c : {data_config, model_config})
    if (!c.empty()) configs.push_back(abs(c));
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

}  // namespace

void register_run(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("run", "Run an experiment end to end (simulate, annotate, train, predict, eval, gate, report), "
                                        "reusing cached stages");
  struct Opts {
    std::string config;
    std::string out_dir;
    bool force = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Experiment YAML (configs/experiments/*.yaml)")->required();
  cmd->add_flag("--force", o->force, "Re-run every stage even when its cached output exists");
  cmd->add_option("--out-dir", o->out_dir, "Override the experiment's out_dir");
  CLI::App* root = &app;
  cmd->callback([o, &ctx, root]() {
    const ConfigNode cfg = ConfigNode::load_file(o->config);
    const std::string name = cfg.get<std::string>("name");
    const std::string configured_out = cfg.get<std::string>("out_dir", "out/" + name);
    const fs::path out_dir = o->out_dir.empty() ? configured_out : o->out_dir;
    const ConfigNode stages = cfg.child("stages");
    cfg.finish();
    auto read_text = [&](const std::string& p, const std::string& key) {
      if (!fs::exists(p)) stages.fail_key(key, "file '" + p + "' not found");
      return read_file(p);
    };
    auto has_cmd = [&](const std::string& sub) {
      for (const auto* s : root->get_subcommands({})) if (s->get_name() == sub) return true;
      return false;
    };

    std::vector<Stage> plan;
    std::string upstream = "hocc-0.1.0";
    fs::path dataset, run_dir, pred_dir, result, fidelity, gate, manifest;
    std::string model_config, data_config, pred_split = "val";
    const std::vector<std::string> order = {"simulate", "annotate", "train", "predict", "eval", "gate", "report"};
    for (const auto& k : stages.keys())
      if (std::find(order.begin(), order.end(), k) == order.end())
        stages.fail_key(k, "unknown stage (stages: simulate, annotate, train, predict, eval, gate, report)");
    for (const auto& st : order) {
      if (!stages.has(st)) continue;
      const ConfigNode s = stages.child(st);
      Stage g;
      g.name = st;
      std::string key = upstream + "|" + st;
      if (st == "simulate") {
        const std::string c = s.get<std::string>("config");
        key += read_text(c, "simulate.config");
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("data-" + g.hash);
        g.args = {"simulate", "--config", c, "--out", g.out.string()};
        data_config = c;
        dataset = g.out;
      } else if (st == "annotate") {
        const std::string poses = s.get<std::string>("poses", "gt");
        const bool fid = s.get<bool>("fidelity", false);
        const int fid_stride = s.get<int>("fidelity_stride", 6);
        if (fid_stride < 1) s.fail_key("fidelity_stride", "expected a positive frame stride");
        key += poses + (fid ? "+fidelity/" + std::to_string(fid_stride) : "");
        g.hash = fnv1a_hex(key);
        g.out = dataset / (".annotate-" + g.hash);
        g.args = {"annotate", "--data", dataset.string(), "--poses", poses};
        if (fid) {
          fidelity = out_dir / ("fidelity-" + g.hash + ".json");
          g.args.insert(g.args.end(), {"--fidelity", fidelity.string(), "--fidelity-stride", std::to_string(fid_stride)});
        }
      } else if (st == "train") {
        const std::string c = s.get<std::string>("config");
        const int max_steps = s.get<int>("max_steps", 0);  // 0: as the model config's train section says
        if (max_steps < 0) s.fail_key("max_steps", "expected a number of steps >= 0");
        key += read_text(c, "train.config") + "|steps=" + std::to_string(max_steps);
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("run-" + g.hash);
        g.args = {"train", "--config", c, "--data", dataset.string(), "--out", g.out.string()};
        if (max_steps > 0) g.args.insert(g.args.end(), {"--max-steps", std::to_string(max_steps)});
        model_config = c;
        run_dir = g.out;
      } else if (st == "predict") {
        const std::string split = s.get<std::string>("split", "val");
        pred_split = split;
        key += split;
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("pred-" + g.hash);
        g.args = {"predict", "--run", run_dir.string(), "--data", dataset.string(), "--split", split, "--out",
                  g.out.string()};
        pred_dir = g.out;
      } else if (st == "eval") {
        const std::string preset = s.get<std::string>("preset", "humanoid");
        key += preset;
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("result-" + g.hash + ".json");
        g.args = {"eval", "--gt", dataset.string(), "--pred", pred_dir.string(), "--split", pred_split, "--preset",
                  preset, "--out", g.out.string()};
        result = g.out;
      } else if (st == "gate") {
        if (result.empty()) s.fail("the gate stage needs an eval stage before it");
        const std::string c = s.get<std::string>("config");
        const std::string b = s.get<std::string>("baseline");
        key += read_text(c, "gate.config") + "|" + read_text(b, "gate.baseline");
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("gate-" + g.hash + ".json");
        g.args = {"gate", "--result", result.string(), "--baseline", b, "--config", c, "--out", g.out.string()};
        gate = g.out;  // the report's hash follows this one: the report shows the gate's outcome
      } else if (st == "report") {
        g.hash = fnv1a_hex(key);
        g.out = out_dir / ("report-" + g.hash);
        manifest = out_dir / ("manifest-" + g.hash + ".json");
        g.args = {"report", "--results", manifest.string(), "--out", g.out.string(), "--force"};
      }
      s.finish();
      upstream = g.hash;
      plan.push_back(std::move(g));
    }
    stages.finish();

    fs::create_directories(out_dir);
    nlohmann::json timings = nlohmann::json::object();
    fs::path last_output;
    bool gate_failed = false;
    for (const auto& g : plan) {
      const fs::path marker = g.out.extension() == ".json" ? fs::path(g.out.string() + ".done")
                                                           : (g.name == "annotate" ? g.out : g.out / ".done");
      if (!has_cmd(g.name)) {
        std::fprintf(stderr, "hocc run: stage '%s' is not part of this build; stopping after the stages before it\n",
                     g.name.c_str());
        break;
      }
      if (!o->force && fs::exists(marker)) {
        std::fprintf(stderr, "hocc run: %-8s cached (%s)\n", g.name.c_str(), g.out.c_str());
        last_output = g.out;
        continue;
      }
      std::fprintf(stderr, "hocc run: %-8s running: hocc", g.name.c_str());
      for (const auto& a : g.args) std::fprintf(stderr, " %s", a.c_str());
      std::fprintf(stderr, "\n");
      if (g.name != "annotate" && fs::exists(g.out)) fs::remove_all(g.out);
      if (g.name == "report") {
        write_file_atomically(manifest, make_manifest(name, o->config, data_config, model_config, dataset, run_dir,
                                                      pred_dir, result, fidelity, gate, timings)
                                                .dump(1) + "\n");
      }
      const auto t0 = std::chrono::steady_clock::now();
      const int rc = run_child(g.args);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (g.name == "gate" && rc == 1) {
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
      write_file_atomically(marker, nlohmann::json({{"stage", g.name}, {"seconds", secs}}).dump() + "\n");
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
