// Planning an experiment (experiment.h): stage folders, arguments and cache keys.
//
// The key strings below are what existing caches were made with: changing one re-runs every
// cached stage of every experiment, so each is kept exactly as it was.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <optional>
#include <sstream>

#include "core/hash.h"
#include "eval/experiment/experiment.h"

namespace fs = std::filesystem;

namespace hocc::experiment {

namespace {

// The cache key's 12 hex digits: short enough for folder names.
std::string key_hex(const std::string& s) { return fnv1a_hex(s).substr(0, 12); }

Stage named(std::string name, std::string kind) {
  Stage s;
  s.name = std::move(name);
  s.kind = std::move(kind);
  return s;
}

// Appends a stage with the fields every stage shares filled in; returns its index.
size_t add(Plan* p, const fs::path& cwd, Stage s) {
  s.cwd = cwd;
  // Folders hold their marker; a file output gets one beside it; annotate sets its own.
  if (s.done.empty()) s.done = s.out.extension() == ".json" ? fs::path(s.out.string() + ".done") : s.out / ".done";
  s.log = p->out_dir / "logs" / (s.kind + "-" + s.hash + ".log");
  p->stages.push_back(std::move(s));
  return p->stages.size() - 1;
}

// Appends the evaluation `e` (name, hash, out and inputs set) of `eval_args` ("eval" and its
// options but --shard and --out), after the stages `deps`: one eval stage, or with shards > 1 that
// many eval stages side by side (on a cluster) and the exact merge of their results into e.out.
// The key is the unsharded one, since the metrics are equal (hocc merge). Returns the index of the
// stage that writes e.out.
size_t add_eval(Plan* p, const fs::path& cwd, Stage e, const std::vector<std::string>& eval_args, int shards,
                const std::vector<size_t>& deps) {
  if (shards <= 1) {
    e.args = eval_args;
    e.args.insert(e.args.end(), {"--out", e.out.string()});
    e.deps = deps;
    return add(p, cwd, e);
  }
  const std::string n = std::to_string(shards);
  e.kind = "merge";
  e.args = {"merge"};
  e.deps.clear();
  for (int k = 0; k < shards; ++k) {
    Stage sh = named(e.name + ".shard" + std::to_string(k), "eval");
    sh.hash = key_hex(e.hash + "|shard" + std::to_string(k) + "/" + n);
    sh.out = p->out_dir / ("result-" + e.hash + ".shard" + std::to_string(k) + "of" + n + ".json");
    sh.args = eval_args;
    sh.args.insert(sh.args.end(), {"--shard", std::to_string(k) + "/" + n, "--out", sh.out.string()});
    sh.inputs = e.inputs;
    sh.deps = deps;
    e.args.push_back(sh.out.string());
    e.deps.push_back(add(p, cwd, sh));
  }
  e.inputs.assign(e.args.begin() + 1, e.args.end());
  e.args.insert(e.args.end(), {"--out", e.out.string()});
  return add(p, cwd, e);
}

// A dataset planned: the key its trainings hash, its folder, the stage that finishes it.
struct PlannedData {
  std::string hash;
  fs::path dir;
  std::vector<size_t> deps;
};

// Appends the simulate and (with `annotate`) annotate stages of the data config `sim`, named
// "<stage><tag>", unless the dataset is planned already: a pretraining on the experiment's own data
// shares its stages, its annotation too (two annotations of one folder would race; the parser
// refuses other poses for it). `fidelity_out`: where annotate's comparison goes (main data only).
PlannedData add_data(Plan* p, const fs::path& cwd, const std::string& tag, const SimulateSpec& sim,
                     const std::optional<AnnotateSpec>& annotate, fs::path* fidelity_out) {
  auto planned = [&](const std::string& hash) -> std::optional<size_t> {
    for (size_t i = 0; i < p->stages.size(); ++i)
      if (p->stages[i].hash == hash) return i;
    return std::nullopt;
  };
  PlannedData d;
  Stage g = named("simulate" + tag, "simulate");
  g.hash = key_hex("hocc-0.1.0|simulate" + sim.config_text);
  g.out = d.dir = p->out_dir / ("data-" + g.hash);
  g.args = {"simulate", "--config", sim.config, "--out", g.out.string()};
  g.inputs = {sim.config};
  d.hash = g.hash;
  const auto si = planned(g.hash);
  d.deps = {si ? *si : add(p, cwd, g)};
  if (!annotate) return d;
  const AnnotateSpec& a = *annotate;
  Stage n = named("annotate" + tag, "annotate");
  n.hash =
      key_hex(d.hash + "|annotate" + a.poses + (a.fidelity ? "+fidelity/" + std::to_string(a.fidelity_stride) : ""));
  // Annotation rewrites the dataset in place: its marker lives there, and it is never removed.
  n.out = n.done = d.dir / (".annotate-" + n.hash);
  n.keep_output = true;
  n.args = {"annotate", "--data", d.dir.string(), "--poses", a.poses};
  if (a.fidelity && fidelity_out) {
    *fidelity_out = p->out_dir / ("fidelity-" + n.hash + ".json");
    n.args.insert(n.args.end(),
                  {"--fidelity", fidelity_out->string(), "--fidelity-stride", std::to_string(a.fidelity_stride)});
  }
  n.inputs = {d.dir.string()};
  n.deps = d.deps;
  for (size_t i = 0; i < p->stages.size(); ++i)
    if (p->stages[i].kind == "annotate" && p->stages[i].inputs == n.inputs) {
      d.hash = p->stages[i].hash;
      d.deps = {i};
      return d;
    }
  d.hash = n.hash;
  d.deps = {add(p, cwd, n)};
  return d;
}

// The training stage of `config` (planned at `config_path`) on `data`; `extra_key` is appended to
// its key (a pretraining's key and options for a model that starts from it).
Stage train_stage(const std::string& name, const fs::path& config_path, const std::string& config_text, int max_steps,
                  const PlannedData& data, const fs::path& out_dir, const std::string& extra_key) {
  Stage t = named(name, "train");
  t.hash = key_hex(data.hash + "|train" + config_text + "|steps=" + std::to_string(max_steps) + extra_key);
  t.out = out_dir / ("run-" + t.hash);
  t.args = {"train", "--config", config_path.string(), "--data", data.dir.string(), "--out", t.out.string()};
  if (max_steps > 0) t.args.insert(t.args.end(), {"--max-steps", std::to_string(max_steps)});
  // A training killed part-way (a session's end, a signal) continues from its last checkpoint.
  t.resume_from = t.out / "checkpoint.pt";
  t.resume_args = {"--resume"};
  t.inputs = {config_path.string(), data.dir.string()};
  t.deps = data.deps;
  return t;
}

}  // namespace

Plan plan_sharded_eval(const ShardedEval& s) {
  Plan p;
  p.name = "eval";
  p.out_dir = s.work_dir;
  std::string key = "hocc-eval";
  for (const auto& a : s.eval_args) key += "|" + a;
  Stage e = named("eval", "eval");
  e.hash = key_hex(key + "|" + s.out.string());
  e.out = s.out;
  e.done = s.work_dir / ("result-" + e.hash + ".done");  // the user named one file: nothing else beside it
  e.inputs = s.inputs;
  add_eval(&p, s.cwd.empty() ? fs::current_path() : s.cwd, e, s.eval_args, s.shards, {});
  for (Stage& g : p.stages) g.sbatch = s.sbatch;
  return p;
}

Plan plan_experiment(const ExperimentConfig& exp, const PlanOptions& opt) {
  Plan p;
  p.experiment = exp.path;
  p.name = exp.name;
  p.out_dir = opt.out_dir.empty() ? fs::path(exp.out_dir) : opt.out_dir;
  p.ablations = exp.ablations;
  p.findings = exp.findings;
  const fs::path cwd = opt.cwd.empty() ? fs::current_path() : opt.cwd;
  const fs::path& out_dir = p.out_dir;

  PlannedData data{"hocc-0.1.0", {}, {}};  // no stages without simulate
  if (exp.simulate) {
    data = add_data(&p, cwd, "", *exp.simulate, exp.annotate, &p.fidelity);
    p.data_config = exp.simulate->config;
    p.dataset = data.dir;
  }
  const std::vector<size_t>& data_deps = data.deps;
  const std::string& data_hash = data.hash;
  const std::string dataset = p.dataset.string();

  // Pretrainings, each on its own data; the models that start from one depend on its run.
  std::map<std::string, size_t> pretrain_stage;
  for (const PretrainSpec& pt : exp.pretrain) {
    // An entry no model starts from (e.g. inherited through `base:`) is not run.
    if (std::none_of(exp.models.begin(), exp.models.end(), [&](const ModelSpec& m) { return m.init_from == pt.name; }))
      continue;
    const std::string tag = "[pretrain:" + pt.name + "]";
    AnnotateSpec a;
    a.poses = pt.poses;
    const PlannedData pd = add_data(&p, cwd, tag, pt.data, a, nullptr);
    pretrain_stage[pt.name] = add(
        &p, cwd, train_stage("pretrain[" + pt.name + "]", pt.config, pt.config_text, pt.max_steps, pd, out_dir, ""));
  }

  const bool multi = exp.models.size() > 1;
  auto stage_name = [&](const char* st, const ModelSpec& m) {
    return multi ? std::string(st) + "[" + m.name + "]" : std::string(st);
  };
  std::vector<std::string> eval_hashes;
  std::vector<size_t> report_deps = data_deps, model_last;
  for (const ModelSpec& m : exp.models) {
    PlannedModel pm;
    pm.name = m.name;
    pm.group = m.group.empty() ? m.name : m.group;
    pm.seed = m.seed;
    pm.config = m.config;
    pm.main = m.main;
    pm.init_from = m.init_from;
    pm.settings = m.settings;
    // A model that starts from a pretraining: its config with train.init_from set to that run,
    // keyed by the config as written and the pretraining's key (not by the run's path, so that
    // --out-dir keeps the key).
    std::string config_text = m.config_text, init_key;
    const bool started = !m.init_from.empty();
    const size_t pre = started ? pretrain_stage.at(m.init_from) : 0;
    if (started) {
      YAML::Node cfg = YAML::Load(m.config_text);
      cfg["train"]["init_from"] = p.stages[pre].out.string();
      const PretrainSpec& pt =
          *std::find_if(exp.pretrain.begin(), exp.pretrain.end(), [&](const auto& q) { return q.name == m.init_from; });
      if (!pt.blocks.empty()) cfg["train"]["init_blocks"] = pt.blocks;
      if (pt.freeze) cfg["train"]["freeze"] = pt.blocks;
      YAML::Emitter em;
      em << cfg;
      config_text = "# " + m.config + " of run '" + m.name + "' started from pretrain '" + m.init_from +
                    "' (train.init_from, hocc run)\n" + std::string(em.c_str()) + "\n";
      init_key = "|init_from=" + p.stages[pre].hash + (pt.freeze ? "|freeze" : "") + "|blocks";
      for (const auto& b : pt.blocks) init_key += "," + b;
    }
    if (m.overridden || started) {
      pm.config = out_dir / "configs" / (m.name + "-" + key_hex(config_text) + ".yaml");
      p.files.push_back({pm.config, config_text});
    }
    Stage t = train_stage(stage_name("train", m), pm.config, m.config_text, m.max_steps, data, out_dir, init_key);
    pm.run_dir = t.out;
    if (started) {
      t.inputs.push_back(p.stages[pre].out.string());
      t.deps.push_back(pre);
    }
    const size_t ti = add(&p, cwd, t);
    std::string eval_hash;
    if (exp.predict_split) {
      const std::string& split = *exp.predict_split;
      Stage s = named(stage_name("predict", m), "predict");
      s.hash = key_hex(p.stages[ti].hash + "|predict" + split);
      s.out = pm.pred_dir = out_dir / ("pred-" + s.hash);
      s.args = {"predict", "--run", pm.run_dir.string(), "--data", dataset, "--split", split, "--out", s.out.string()};
      s.inputs = {pm.run_dir.string(), dataset};
      s.deps = {ti};
      const size_t pi = add(&p, cwd, s);
      if (exp.eval_preset) {
        Stage e = named(stage_name("eval", m), "eval");
        e.hash = eval_hash = key_hex(p.stages[pi].hash + "|eval" + *exp.eval_preset);
        e.out = pm.result = out_dir / ("result-" + e.hash + ".json");
        const std::vector<std::string> eval_args = {
            "eval", "--gt", dataset, "--pred", pm.pred_dir.string(), "--split", split, "--preset", *exp.eval_preset};
        e.inputs = {dataset, pm.pred_dir.string()};
        report_deps.push_back(add_eval(&p, cwd, e, eval_args, exp.eval_shards, {pi}));
      }
    }
    model_last.push_back(p.stages.size() - 1);  // its eval when there is one (a gate needs one)
    eval_hashes.push_back(eval_hash);
    p.models.push_back(pm);
  }

  std::string report_key = data_hash;
  for (size_t i = 0; i < exp.models.size(); ++i)
    report_key +=
        "|" + p.models[i].name + ":" + (eval_hashes[i].empty() ? p.models[i].config.string() : eval_hashes[i]);
  if (exp.gate) {
    const GateSpec& gs = *exp.gate;
    const PlannedModel& gated = p.models[gs.model];
    Stage g = named("gate", "gate");
    g.hash = key_hex(eval_hashes[gs.model] + "|gate" + gs.config_text + "|" + gs.baseline_text);
    g.out = p.gate = out_dir / ("gate-" + g.hash + ".json");
    g.args = {"gate",    "--result", gated.result.string(), "--baseline", gs.baseline, "--config",
              gs.config, "--out",    g.out.string()};
    g.inputs = {gated.result.string(), gs.baseline, gs.config};
    g.deps = {model_last[gs.model]};
    g.exit1_is_verdict = true;
    report_key += "|gate:" + g.hash;  // the report shows the gate's outcome
    report_deps.push_back(add(&p, cwd, g));
  }
  if (exp.has_ablations) report_key += "|ablations:" + exp.ablations.dump();
  if (!exp.findings.empty()) report_key += "|findings:" + exp.findings.dump();
  if (exp.report) {
    Stage g = named("report", "report");
    g.hash = key_hex(report_key + "|report");
    g.out = out_dir / ("report-" + g.hash);
    p.manifest = out_dir / ("manifest-" + g.hash + ".json");
    g.args = {"report", "--results", p.manifest.string(), "--out", g.out.string(), "--force"};
    g.inputs = {p.manifest.string()};
    g.deps = report_deps;
    g.needs_manifest = true;
    add(&p, cwd, g);
  }
  // Each job's resources: its kind's options over the defaults, one per sbatch option.
  for (Stage& g : p.stages) {
    std::map<std::string, std::string> by_option;
    for (const char* from : {"default", g.kind.c_str()}) {
      const auto it = exp.slurm.find(from);
      if (it == exp.slurm.end()) continue;
      for (const std::string& o : it->second) by_option[o.substr(0, o.find('='))] = o;
    }
    for (const auto& [name, o] : by_option) g.sbatch.push_back(o);
  }
  return p;
}

}  // namespace hocc::experiment
