// Planning an experiment (experiment.h): stage folders, arguments and cache keys.
//
// The key strings below are what existing caches were made with: changing one re-runs every
// cached stage of every experiment, so each is kept exactly as it was.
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

  std::string upstream = "hocc-0.1.0";
  std::vector<size_t> data_deps;  // the stage that finishes the dataset (none without simulate)
  if (exp.simulate) {
    Stage g = named("simulate", "simulate");
    g.hash = key_hex(upstream + "|simulate" + exp.simulate->config_text);
    g.out = out_dir / ("data-" + g.hash);
    g.args = {"simulate", "--config", exp.simulate->config, "--out", g.out.string()};
    g.inputs = {exp.simulate->config};
    p.data_config = exp.simulate->config;
    p.dataset = g.out;
    upstream = g.hash;
    data_deps = {add(&p, cwd, g)};
  }
  if (exp.annotate) {
    const AnnotateSpec& a = *exp.annotate;
    Stage g = named("annotate", "annotate");
    g.hash = key_hex(upstream + "|annotate" + a.poses +
                     (a.fidelity ? "+fidelity/" + std::to_string(a.fidelity_stride) : ""));
    // Annotation rewrites the dataset in place: its marker lives there, and it is never removed.
    g.out = g.done = p.dataset / (".annotate-" + g.hash);
    g.keep_output = true;
    g.args = {"annotate", "--data", p.dataset.string(), "--poses", a.poses};
    if (a.fidelity) {
      p.fidelity = out_dir / ("fidelity-" + g.hash + ".json");
      g.args.insert(g.args.end(),
                    {"--fidelity", p.fidelity.string(), "--fidelity-stride", std::to_string(a.fidelity_stride)});
    }
    g.inputs = {p.dataset.string()};
    g.deps = data_deps;
    upstream = g.hash;
    data_deps = {add(&p, cwd, g)};
  }
  const std::string data_hash = upstream;
  const std::string dataset = p.dataset.string();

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
    pm.settings = m.settings;
    if (m.overridden) {
      pm.config = out_dir / "configs" / (m.name + "-" + key_hex(m.config_text) + ".yaml");
      p.files.push_back({pm.config, m.config_text});
    }
    Stage t = named(stage_name("train", m), "train");
    t.hash = key_hex(data_hash + "|train" + m.config_text + "|steps=" + std::to_string(m.max_steps));
    t.out = pm.run_dir = out_dir / ("run-" + t.hash);
    t.args = {"train", "--config", pm.config.string(), "--data", dataset, "--out", t.out.string()};
    if (m.max_steps > 0) t.args.insert(t.args.end(), {"--max-steps", std::to_string(m.max_steps)});
    // A training killed part-way (a session's end, a signal) continues from its last checkpoint.
    t.resume_from = t.out / "checkpoint.pt";
    t.resume_args = {"--resume"};
    t.inputs = {pm.config.string(), dataset};
    t.deps = data_deps;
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
