// Reading an experiment file (experiment.h). The checks run in file order, stage by stage, so that
// the first error reported is the first one a reader of the file meets.
#include "eval/experiment/experiment.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/parallel.h"
#include "core/config_base.h"
#include "core/error.h"
#include "core/names.h"

namespace fs = std::filesystem;

namespace hocc::experiment {

namespace {

// The leaves of an override as settings ("network.modality": "lidar"), for the ablation tables.
void flatten(const YAML::Node& n, const std::string& prefix, nlohmann::json* out) {
  if (n.IsMap()) {
    for (auto it = n.begin(); it != n.end(); ++it)
      flatten(it->second, prefix.empty() ? it->first.as<std::string>() : prefix + "." + it->first.as<std::string>(),
              out);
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

// The text of a file the experiment names at `key` of `node`: a config's with its `base:` merged
// (core/config_base.h), since that is what the stage reads and so what its cache key must hash.
std::string read_text(const std::string& p, const ConfigNode& node, const std::string& key, bool config = true) {
  if (!fs::exists(p)) node.fail_key(key, "file '" + p + "' not found");
  return config ? resolve_config_text(p) : read_file(p);
}

// Reads max_steps and appends the model (run names are unique).
void add_model(const ConfigNode& s, ModelSpec m, std::vector<ModelSpec>* models) {
  m.max_steps = s.get<int>("max_steps", 0);  // 0: as the model config's train section says
  if (m.max_steps < 0) s.fail_key("max_steps", "expected a number of steps >= 0");
  for (const auto& other : *models)
    if (other.name == m.name) s.fail_key("name", "run name '" + m.name + "' is used twice");
  models->push_back(std::move(m));
}

// The text parsed as YAML; an error at `key` of `s` naming `path` when it is not YAML.
YAML::Node load_yaml(const std::string& text, const ConfigNode& s, const std::string& key, const std::string& path) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    s.fail_key(key, "'" + path + "' is not valid YAML: " + e.what());
  }
}

// One entry of `models:`, with its optional override of the base config (docs/EXPERIMENTS.md).
ModelSpec read_model_entry(const ConfigNode& s, const std::string& experiment_path,
                           const std::vector<PretrainSpec>& pretrain) {
  ModelSpec m;
  m.name = s.get<std::string>("name");
  if (!is_safe_name(m.name)) s.fail_key("name", std::string("expected ") + kSafeNameRule);  // a file name
  m.config = s.get<std::string>("config");
  const std::string base_text = read_text(m.config, s, "config");
  m.main = s.get<bool>("main", true);
  if (s.has("override")) {
    const ConfigNode ov = s.child("override");
    if (!ov.yaml().IsMap()) ov.fail("expected a map of the model config's keys to replace");
    YAML::Emitter em;
    em << merge_config(load_yaml(base_text, s, "config", m.config), ov.yaml());
    // The model config's own reader checks the override's keys when `hocc train` loads it.
    m.config_text = "# " + m.config + " with the override of run '" + m.name + "' in " + experiment_path +
                    " (hocc run)\n" + std::string(em.c_str()) + "\n";
    m.overridden = true;
    flatten(ov.yaml(), "", &m.settings);
  } else {
    m.config_text = base_text;
  }
  if (s.has("init_from")) {
    m.init_from = s.get<std::string>("init_from");
    const bool known =
        std::any_of(pretrain.begin(), pretrain.end(), [&](const PretrainSpec& p) { return p.name == m.init_from; });
    if (!known) s.fail_key("init_from", "'" + m.init_from + "' is not the name of an entry of the pretrain stage");
    const YAML::Node text = load_yaml(m.config_text, s, "config", m.config);
    // The planner sets these from the pretrain entry; one place says what a model takes from it.
    for (const char* k : {"init_from", "init_blocks", "freeze"})
      if (text["train"] && text["train"][k])
        s.fail_key("init_from", std::string("the model config sets train.") + k +
                                    ", which the pretrain entry sets (its blocks and freeze)");
  }
  if (s.has("settings")) {
    const ConfigNode st = s.child("settings");
    if (!st.yaml().IsMap()) st.fail("expected a map of setting names to values (ablation variables)");
    for (const auto& k : st.keys()) flatten(st.yaml()[k], k, &m.settings);
  }
  return m;
}

// A list of distinct training seeds (>= 0) at `key`.
std::vector<int> read_seeds(const ConfigNode& node, const std::string& key) {
  const std::vector<int> seeds = node.get<std::vector<int>>(key);
  if (seeds.empty()) node.fail_key(key, "expected at least one seed");
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (seeds[i] < 0) node.fail_key(key, "expected seeds >= 0");
    for (size_t j = 0; j < i; ++j)
      if (seeds[j] == seeds[i]) node.fail_key(key, "seed " + std::to_string(seeds[i]) + " is listed twice");
  }
  return seeds;
}

// The model once per seed: the config's own seed keeps its text (and so its cache); another seed
// is the text with `seed:` replaced, under a header that does not name the experiment, so that
// experiments sharing an out_dir share their seeded runs too. The first seed keeps the run name,
// the others get "-s<seed>".
void add_seeded(const ConfigNode& s, ModelSpec m, const std::vector<int>& seeds, std::vector<ModelSpec>* models) {
  m.group = m.name;
  if (seeds.empty()) return add_model(s, std::move(m), models);
  const YAML::Node text = load_yaml(m.config_text, s, "config", m.config);
  if (text["train"] && text["train"]["seed"])
    s.fail_key("config", "'" + m.config + "' sets train.seed, which would override the seeds of `seeds:`");
  const int own = text["seed"] ? text["seed"].as<int>() : 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    ModelSpec v = m;
    v.seed = seeds[i];
    if (i > 0) v.name = m.name + "-s" + std::to_string(seeds[i]);
    if (seeds[i] != own) {
      YAML::Node seeded = YAML::Clone(text);
      seeded["seed"] = seeds[i];
      YAML::Emitter em;
      em << seeded;
      v.config_text = "# " + m.config + (m.overridden ? " with the override of run '" + m.group + "'" : "") +
                      " with seed " + std::to_string(seeds[i]) + " (`seeds:`, hocc run)\n" + std::string(em.c_str()) +
                      "\n";
      v.overridden = true;
    }
    add_model(s, std::move(v), models);
  }
}

void read_models(const ConfigNode& stages, const std::string& experiment_path, ExperimentConfig* exp) {
  if (stages.has("train")) {
    const ConfigNode s = stages.child("train");
    ModelSpec m;
    m.config = s.get<std::string>("config");
    m.config_text = read_text(m.config, s, "config");
    m.name = fs::path(m.config).stem().string();
    add_seeded(s, m, exp->seeds, &exp->models);
    s.finish();
  } else if (stages.has("models")) {
    const std::vector<ConfigNode> list = stages.list("models");
    if (list.empty()) stages.fail_key("models", "expected at least one model");
    for (const ConfigNode& s : list) {
      // An entry's own `seeds:` (e.g. [0] for a non-learned reference) replaces the experiment's.
      const std::vector<int> seeds = s.has("seeds") ? read_seeds(s, "seeds") : exp->seeds;
      add_seeded(s, read_model_entry(s, experiment_path, exp->pretrain), seeds, &exp->models);
      s.finish();
    }
  }
}

// `pretrain:` [{name, data, config, poses, max_steps, blocks, freeze}]: trainings on datasets of their own whose
// runs start the models that name them (`init_from:`).
void read_pretrain(const ConfigNode& stages, ExperimentConfig* exp) {
  const std::vector<ConfigNode> list = stages.list("pretrain");
  if (list.empty()) stages.fail_key("pretrain", "expected at least one entry {name, data, config}");
  for (const ConfigNode& s : list) {
    PretrainSpec p;
    p.name = s.get<std::string>("name");
    if (!is_safe_name(p.name)) s.fail_key("name", std::string("expected ") + kSafeNameRule);
    for (const auto& other : exp->pretrain)
      if (other.name == p.name) s.fail_key("name", "pretrain name '" + p.name + "' is used twice");
    p.data.config = s.get<std::string>("data");
    p.data.config_text = read_text(p.data.config, s, "data");
    p.poses = s.get<std::string>("poses", "gt");
    p.config = s.get<std::string>("config");
    p.config_text = read_text(p.config, s, "config");
    p.max_steps = s.get<int>("max_steps", 0);
    if (p.max_steps < 0) s.fail_key("max_steps", "expected a number of steps >= 0");
    p.blocks = s.get<std::vector<std::string>>("blocks", {});
    p.freeze = s.get<bool>("freeze", false);
    if (p.freeze && p.blocks.empty()) s.fail_key("freeze", "needs `blocks:` (the blocks that stay as pretrained)");
    s.finish();
    exp->pretrain.push_back(std::move(p));
  }
}

void read_gate(const ConfigNode& stages, ExperimentConfig* exp) {
  const ConfigNode s = stages.child("gate");
  if (!exp->eval_preset) s.fail("the gate stage needs an eval stage before it");
  GateSpec g;
  g.config = s.get<std::string>("config");
  g.baseline = s.get<std::string>("baseline");
  const auto& models = exp->models;
  if (s.has("run")) {
    const std::string rn = s.get<std::string>("run");
    const auto it = std::find_if(models.begin(), models.end(), [&](const ModelSpec& m) { return m.group == rn; });
    if (it == models.end()) s.fail_key("run", "'" + rn + "' is not the name of a model of this experiment");
    g.model = size_t(it - models.begin());
  } else {
    const auto it = std::find_if(models.begin(), models.end(), [](const ModelSpec& m) { return m.main; });
    g.model = it == models.end() ? 0 : size_t(it - models.begin());
  }
  // The baseline is looked for first (the order hocc run has always reported them in).
  g.baseline_text = read_text(g.baseline, s, "baseline", false);
  g.config_text = read_text(g.config, s, "config");
  s.finish();
  exp->gate = g;
}

// Ablations of the report (docs/REPORT.md): checked here so that a typo fails before training.
void read_ablations(const ConfigNode& cfg, ExperimentConfig* exp) {
  exp->has_ablations = true;
  for (const ConfigNode& a : cfg.list("ablations")) {
    nlohmann::json j;
    j["name"] = a.get<std::string>("name");
    if (!is_safe_name(j["name"].get<std::string>()))  // the report's table files are named after it
      a.fail_key("name", std::string("expected ") + kSafeNameRule);
    j["title"] = a.get<std::string>("title", j["name"].get<std::string>());
    j["variable"] = a.get<std::string>("variable");
    const auto runs = a.get<std::vector<std::string>>("runs");
    if (runs.empty()) a.fail_key("runs", "expected the names of the runs compared");
    for (const auto& rn : runs) {
      bool found = false;
      for (const auto& m : exp->models) found = found || m.group == rn;
      if (!found) a.fail_key("runs", "'" + rn + "' is not the name of a model of this experiment");
    }
    j["runs"] = runs;
    a.finish();
    exp->ablations.push_back(j);
  }
}

// The report's findings: each a claim that run `better` scores above run `worse` on `metrics`.
// `slurm:` {default|<stage kind>: {cpus, mem, time, gres, partition}} -> sbatch options.
void read_slurm(const ConfigNode& cfg, ExperimentConfig* exp) {
  const ConfigNode sl = cfg.child("slurm");
  const std::vector<std::string> kinds = {"default", "simulate", "annotate", "train", "predict",
                                          "eval",    "merge",    "gate",     "report"};
  // Letters, digits and the punctuation of Slurm's values (8G, 1-12:00:00, gpu:a100:2); no spaces.
  auto word = [](const std::string& v, const std::string& extra) {
    if (v.empty()) return false;
    for (const char c : v)
      if (!std::isalnum(static_cast<unsigned char>(c)) && extra.find(c) == std::string::npos) return false;
    return true;
  };
  for (const auto& kind : sl.keys()) {
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end())
      sl.fail_key(kind,
                  "expected default or a stage kind (simulate, annotate, train, predict, eval, merge, gate, report)");
    const ConfigNode r = sl.child(kind);
    std::vector<std::string>& opts = exp->slurm[kind];
    if (r.has("cpus")) {
      const int cpus = r.get<int>("cpus");
      if (cpus < 1 || cpus > kMaxThreads) r.fail_key("cpus", "expected 1.." + std::to_string(kMaxThreads));
      opts.push_back("--cpus-per-task=" + std::to_string(cpus));
    }
    const std::pair<const char*, const char*> text[] = {
        {"mem", ""}, {"time", ":-"}, {"gres", ":_-"}, {"partition", "_-"}};
    for (const auto& [key, extra] : text) {
      if (!r.has(key)) continue;
      const std::string v = r.get<std::string>(key);
      if (!word(v, extra))
        r.fail_key(key, "'" + v + "' is not a Slurm value (e.g. mem: 8G, time: 4:00:00, gres: gpu:1)");
      opts.push_back(std::string("--") + key + "=" + v);
    }
    r.finish();
  }
  sl.finish();
}

void read_findings(const ConfigNode& cfg, ExperimentConfig* exp) {
  auto is_model = [&](const std::string& rn) {
    for (const auto& m : exp->models)
      if (m.group == rn) return true;
    return false;
  };
  for (const ConfigNode& f : cfg.list("findings")) {
    nlohmann::json j;
    j["claim"] = f.get<std::string>("claim");
    for (const char* k : {"better", "worse"}) {
      const std::string rn = f.get<std::string>(k);
      if (!is_model(rn)) f.fail_key(k, "'" + rn + "' is not the name of a model of this experiment");
      j[k] = rn;
    }
    if (j["better"] == j["worse"]) f.fail_key("worse", "a run is compared with itself");
    const auto metrics = f.get<std::vector<std::string>>("metrics", {"mIoU", "RayIoU"});
    if (metrics.empty()) f.fail_key("metrics", "expected mIoU, RayIoU, geometric_IoU or RayPQ");
    for (const auto& mt : metrics)
      if (mt != "mIoU" && mt != "RayIoU" && mt != "geometric_IoU" && mt != "RayPQ")
        f.fail_key("metrics", "'" + mt + "' is not one of mIoU, RayIoU, geometric_IoU, RayPQ");
    j["metrics"] = metrics;
    j["report"] = f.get<std::string>("report", "");
    f.finish();
    exp->findings.push_back(j);
  }
}

}  // namespace

ExperimentConfig parse_experiment(const std::string& path) {
  ExperimentConfig exp;
  exp.path = path;
  const ConfigNode cfg = ConfigNode::load_file(path);
  exp.name = cfg.get<std::string>("name");
  exp.out_dir = cfg.get<std::string>("out_dir", "out/" + exp.name);
  const ConfigNode stages = cfg.child("stages");
  if (cfg.has("seeds")) exp.seeds = read_seeds(cfg, "seeds");

  const std::vector<std::string> known = {"simulate", "annotate", "pretrain", "train", "models",
                                          "predict",  "eval",     "gate",     "report"};
  for (const auto& k : stages.keys())
    if (std::find(known.begin(), known.end(), k) == known.end())
      stages.fail_key(
          k, "unknown stage (stages: simulate, annotate, pretrain, train or models, predict, eval, gate, report)");
  if (stages.has("train") && stages.has("models"))
    stages.fail_key("models", "give either one `train` stage or a `models` list, not both");

  if (stages.has("simulate")) {
    const ConfigNode s = stages.child("simulate");
    SimulateSpec sim;
    sim.config = s.get<std::string>("config");
    sim.config_text = read_text(sim.config, s, "config");
    s.finish();
    exp.simulate = sim;
  }
  if (stages.has("annotate")) {
    const ConfigNode s = stages.child("annotate");
    if (!exp.simulate) s.fail("the annotate stage needs a simulate stage before it");
    AnnotateSpec a;
    a.poses = s.get<std::string>("poses", "gt");
    a.fidelity = s.get<bool>("fidelity", false);
    a.fidelity_stride = s.get<int>("fidelity_stride", 6);
    if (a.fidelity_stride < 1) s.fail_key("fidelity_stride", "expected a positive frame stride");
    s.finish();
    exp.annotate = a;
  }
  if (stages.has("pretrain")) {
    if (!stages.has("models")) stages.fail_key("pretrain", "the pretrain stage needs a models list that uses it");
    read_pretrain(stages, &exp);
    // On the experiment's own data a pretraining shares its annotation (the same labels folder).
    const std::vector<ConfigNode> entries = stages.list("pretrain");
    for (size_t i = 0; i < exp.pretrain.size(); ++i)
      if (exp.simulate && exp.pretrain[i].data.config_text == exp.simulate->config_text &&
          exp.pretrain[i].poses != (exp.annotate ? exp.annotate->poses : std::string("gt")))
        entries[i].fail_key("poses",
                            "its data is the experiment's, annotated with other poses; give it "
                            "a data config of its own");
  }
  read_models(stages, path, &exp);
  if (stages.has("predict")) {
    const ConfigNode s = stages.child("predict");
    exp.predict_split = s.get<std::string>("split", "val");
    s.finish();
  }
  if (stages.has("eval")) {
    const ConfigNode s = stages.child("eval");
    exp.eval_preset = s.get<std::string>("preset", "humanoid");
    exp.eval_shards = s.get<int>("shards", 1);
    if (exp.eval_shards < 1 || exp.eval_shards > 256) s.fail_key("shards", "expected 1..256 shards");
    s.finish();
  }
  if (!exp.models.empty() && !exp.simulate) stages.fail("training needs a simulate stage (the dataset)");
  if (exp.predict_split && exp.models.empty())
    stages.fail_key("predict", "the predict stage needs a train stage or models");
  if (exp.eval_preset && !exp.predict_split) stages.fail_key("eval", "the eval stage needs a predict stage");
  if (stages.has("gate")) read_gate(stages, &exp);
  if (cfg.has("ablations")) read_ablations(cfg, &exp);
  if (cfg.has("findings")) read_findings(cfg, &exp);
  if (cfg.has("slurm")) read_slurm(cfg, &exp);
  if (stages.has("report")) {
    stages.child("report").finish();
    exp.report = true;
  }
  stages.finish();
  cfg.finish();
  return exp;
}

}  // namespace hocc::experiment
