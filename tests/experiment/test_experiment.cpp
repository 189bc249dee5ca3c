// Experiments of `hocc run` called as a library: reading, planning (order, dependencies, keys,
// no side effects) and the local executor with fake stages (no subcommand runs).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "common/test_util.h"
#include "core/error.h"
#include "eval/experiment/executor.h"
#include "eval/experiment/experiment.h"
#include "eval/experiment/manifest.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;
using namespace hocc::experiment;
using hocc::test::error_of;

namespace {

fs::path temp(const std::string& tag) {
  fs::path d = fs::temp_directory_path() / ("hocc_experiment_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A folder with the config files of a quick.yaml-like experiment (fixed texts: the keys of the
// golden test below depend on them) and the experiments, naming them by absolute path (or
// relative to the folder with `relative`).
struct Files {
  fs::path dir, data, model, gate, baseline;
  bool relative = false;
  explicit Files(const std::string& tag) : dir(temp(tag)) {
    data = dir / "data.yaml";
    model = dir / "model.yaml";
    gate = dir / "gate.yaml";
    baseline = dir / "baseline.json";
    write_file_atomically(data, "seed: 7\n");
    write_file_atomically(model, "model: humanoidocc\nseed: 1\nnetwork: {modality: both, past_frames: 2}\n");
    write_file_atomically(gate, "checks:\n  - metric: mIoU\n    max_drop_pp: 1\n");
    write_file_atomically(baseline, "{\"mIoU\": 0.3}\n");
  }
  ~Files() { fs::remove_all(dir); }
  // Writes `text` (DIR stands for dir) as experiment `name`.yaml; returns its path.
  std::string experiment(const std::string& name, std::string text) const {
    const std::string d = relative ? "DIR/" : "DIR";
    for (size_t p; (p = text.find(d)) != std::string::npos;) text.replace(p, d.size(), relative ? "" : dir.string());
    const fs::path f = dir / (name + ".yaml");
    write_file_atomically(f, text);
    return f.string();
  }
  std::string quick() const {
    return experiment("quick",
                      "name: quick\nout_dir: DIR/out\nstages:\n"
                      "  simulate: {config: DIR/data.yaml}\n"
                      "  annotate: {poses: gt, fidelity: true, fidelity_stride: 24}\n"
                      "  train: {config: DIR/model.yaml}\n"
                      "  predict: {split: val}\n  eval: {preset: humanoid}\n"
                      "  gate: {config: DIR/gate.yaml, baseline: DIR/baseline.json}\n  report: {}\n");
  }
  // Two models (one with an override), a gate on the first, an ablation.
  std::string two_models() const {
    return experiment("two",
                      "name: two\nout_dir: DIR/out\nstages:\n"
                      "  simulate: {config: DIR/data.yaml}\n  annotate: {poses: gt}\n"
                      "  models:\n"
                      "    - {name: a, config: DIR/model.yaml, max_steps: 3}\n"
                      "    - {name: b, config: DIR/model.yaml, main: false, override: {network: {modality: lidar}}}\n"
                      "  predict: {split: val}\n  eval: {preset: humanoid}\n"
                      "  gate: {config: DIR/gate.yaml, baseline: DIR/baseline.json}\n  report: {}\n"
                      "ablations:\n  - {name: modality, variable: modality, runs: [b, a]}\n");
  }
};

// Works in `dir` while in scope.
struct CwdGuard {
  fs::path old = fs::current_path();
  explicit CwdGuard(const fs::path& dir) { fs::current_path(dir); }
  ~CwdGuard() { fs::current_path(old); }
};

std::vector<std::string> names(const Plan& p) {
  std::vector<std::string> n;
  for (const auto& s : p.stages) n.push_back(s.name);
  return n;
}

std::map<std::string, std::string> keys(const Plan& p) {
  std::map<std::string, std::string> k;
  for (const auto& s : p.stages) k[s.name] = s.hash;
  return k;
}

// Names of the stages whose key differs between two plans of the same stages.
std::set<std::string> changed(const Plan& a, const Plan& b) {
  const auto ka = keys(a), kb = keys(b);
  std::set<std::string> c;
  for (const auto& [n, h] : ka)
    if (kb.at(n) != h) c.insert(n);
  return c;
}

// Files under `dir`, recursively (what a step left behind).
std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) s.insert(fs::relative(e.path(), dir).string());
  return s;
}

}  // namespace

TEST(Plan, QuickLikeExperimentStagesInOrderWithTheirDependencies) {
  const Files f("order");
  const Plan p = plan_experiment(parse_experiment(f.quick()), {{}, f.dir});
  EXPECT_EQ(names(p), (std::vector<std::string>{"simulate", "annotate", "train", "predict", "eval", "gate", "report"}));
  const std::vector<std::vector<size_t>> deps = {{}, {0}, {1}, {2}, {3}, {4}, {1, 4, 5}};
  for (size_t i = 0; i < p.stages.size(); ++i) {
    const Stage& s = p.stages[i];
    EXPECT_EQ(s.deps, deps[i]) << s.name;
    for (size_t d : s.deps) EXPECT_LT(d, i) << s.name << " runs before a stage it depends on";
    EXPECT_EQ(s.kind, s.args.front()) << s.name;
    EXPECT_EQ(s.cwd, f.dir);
    EXPECT_EQ(s.hash.size(), 12u);
    EXPECT_EQ(s.keep_output, s.kind == "annotate");
    EXPECT_EQ(s.exit1_is_verdict, s.kind == "gate");
    EXPECT_EQ(s.needs_manifest, s.kind == "report");
  }
  const fs::path out = f.dir / "out";
  const Stage& sim = p.stages[0];
  EXPECT_EQ(sim.out, out / ("data-" + sim.hash));
  EXPECT_EQ(sim.done, sim.out / ".done");
  EXPECT_EQ(sim.args, (std::vector<std::string>{"simulate", "--config", f.data.string(), "--out", sim.out.string()}));
  const Stage& ann = p.stages[1];
  EXPECT_EQ(ann.out, sim.out / (".annotate-" + ann.hash));
  EXPECT_EQ(ann.done, ann.out);
  EXPECT_EQ(p.fidelity, out / ("fidelity-" + ann.hash + ".json"));
  EXPECT_EQ(ann.args, (std::vector<std::string>{"annotate", "--data", sim.out.string(), "--poses", "gt", "--fidelity",
                                                p.fidelity.string(), "--fidelity-stride", "24"}));
  const Stage& train = p.stages[2];
  EXPECT_EQ(train.args, (std::vector<std::string>{"train", "--config", f.model.string(), "--data", sim.out.string(),
                                                  "--out", (out / ("run-" + train.hash)).string()}));
  const Stage& eval = p.stages[4];
  EXPECT_EQ(eval.out, out / ("result-" + eval.hash + ".json"));
  EXPECT_EQ(eval.done.string(), eval.out.string() + ".done");
  const Stage& gate = p.stages[5];
  EXPECT_EQ(gate.args, (std::vector<std::string>{"gate", "--result", eval.out.string(), "--baseline",
                                                 f.baseline.string(), "--config", f.gate.string(), "--out",
                                                 (out / ("gate-" + gate.hash + ".json")).string()}));
  const Stage& report = p.stages[6];
  EXPECT_EQ(p.manifest, out / ("manifest-" + report.hash + ".json"));
  EXPECT_EQ(report.args, (std::vector<std::string>{"report", "--results", p.manifest.string(), "--out",
                                                   (out / ("report-" + report.hash)).string(), "--force"}));
  ASSERT_EQ(p.models.size(), 1u);
  EXPECT_EQ(p.models[0].name, "model");  // the config's file stem
  EXPECT_EQ(p.models[0].result, eval.out);
  EXPECT_TRUE(p.files.empty());
}

// The keys existing caches were made with (computed by hocc run before it became this library):
// a change here re-runs every cached stage of every experiment.
TEST(Plan, KeysAreTheOnesExistingCachesUse) {
  Files f("golden");
  // Relative paths, from the experiments' folder: a generated config names its base config and
  // experiment file as written, and its text is in the keys.
  f.relative = true;
  f.quick();
  f.two_models();
  const CwdGuard in(f.dir);
  const Plan p = plan_experiment(parse_experiment("quick.yaml"));
  const std::map<std::string, std::string> golden = {{"simulate", "afacf2f16dd0"}, {"annotate", "d2cd154e1d2c"},
                                                     {"train", "4f2ab147e0b1"},    {"predict", "e57dba9cd4d5"},
                                                     {"eval", "a701d5b32c95"},     {"gate", "343ec2638c94"},
                                                     {"report", "98e3894050bb"}};
  EXPECT_EQ(keys(p), golden);
  EXPECT_EQ(p.stages[0].out, "out/data-afacf2f16dd0");
  const Plan two = plan_experiment(parse_experiment("two.yaml"));
  const std::map<std::string, std::string> golden_two = {{"simulate", "afacf2f16dd0"},   {"annotate", "8fd53cbda83d"},
                                                         {"train[a]", "e871fe099aec"},   {"predict[a]", "834858b2e9b4"},
                                                         {"eval[a]", "005c6006f2a0"},    {"train[b]", "fe8644cb16c6"},
                                                         {"predict[b]", "f65de90b97c8"}, {"eval[b]", "0f3044ac49c7"},
                                                         {"gate", "6109a386affe"},       {"report", "4bc638f80733"}};
  EXPECT_EQ(keys(two), golden_two);
  ASSERT_EQ(two.files.size(), 1u);
  EXPECT_EQ(two.files[0].path, "out/configs/b-4a1823e5bda6.yaml");
  EXPECT_EQ(two.files[0].text,
            "# model.yaml with the override of run 'b' in two.yaml (hocc run)\n"
            "model: humanoidocc\nseed: 1\nnetwork: {modality: lidar, past_frames: 2}\n");
}

TEST(Plan, AChangedTextOrOptionChangesExactlyTheKeysDownstream) {
  const Files f("keys");
  const ExperimentConfig base = parse_experiment(f.two_models());
  const Plan p0 = plan_experiment(base, {{}, f.dir});
  EXPECT_EQ(names(p0), (std::vector<std::string>{"simulate", "annotate", "train[a]", "predict[a]", "eval[a]",
                                                 "train[b]", "predict[b]", "eval[b]", "gate", "report"}));
  auto with = [&](const std::function<void(ExperimentConfig&)>& edit) {
    ExperimentConfig e = base;
    edit(e);
    return plan_experiment(e, {{}, f.dir});
  };
  using Set = std::set<std::string>;
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.models[1].config_text += "# other\n"; })),
            (Set{"train[b]", "predict[b]", "eval[b]", "report"}));  // b is not gated
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.models[0].max_steps = 4; })),
            (Set{"train[a]", "predict[a]", "eval[a]", "gate", "report"}));
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.gate->baseline_text = "{}"; })), (Set{"gate", "report"}));
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.eval_preset = "occ3d"; })),
            (Set{"eval[a]", "eval[b]", "gate", "report"}));
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.ablations[0]["title"] = "x"; })), (Set{"report"}));
  Set all_but_simulate;
  for (const auto& n : names(p0)) all_but_simulate.insert(n);
  all_but_simulate.erase("simulate");
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.annotate->poses = "odometry"; })), all_but_simulate);
  all_but_simulate.insert("simulate");
  EXPECT_EQ(changed(p0, with([](ExperimentConfig& e) { e.simulate->config_text += "# other\n"; })), all_but_simulate);
  // Where the outputs go is not part of what they are.
  EXPECT_TRUE(changed(p0, plan_experiment(base, {f.dir / "elsewhere", f.dir})).empty());
}

// A stage reads its config with the `base:` chain merged in, so a change in a base file is a
// change of the stage (core/config_base.h).
TEST(Plan, BaseFilesArePartOfTheKey) {
  const Files f("base");
  write_file_atomically(f.dir / "data_base.yaml", "seed: 7\nclips: {train: 1}\n");
  write_file_atomically(f.dir / "data_top.yaml", "base: data_base.yaml\nseed: 8\n");
  const std::string exp =
      f.experiment("b", "name: b\nout_dir: DIR/out\nstages:\n  simulate: {config: DIR/data_top.yaml}\n");
  const ExperimentConfig e0 = parse_experiment(exp);
  EXPECT_EQ(e0.simulate->config_text.rfind("# ", 0), 0u);
  EXPECT_NE(e0.simulate->config_text.find("train: 1"), std::string::npos) << e0.simulate->config_text;
  const std::string h0 = plan_experiment(e0, {{}, f.dir}).stages[0].hash;
  write_file_atomically(f.dir / "data_base.yaml", "seed: 7\nclips: {train: 2}\n");
  EXPECT_NE(plan_experiment(parse_experiment(exp), {{}, f.dir}).stages[0].hash, h0);
}

TEST(Plan, ReadingAndPlanningWriteNothing) {
  const Files f("pure");
  const std::string exp = f.two_models();
  const auto before = listing(f.dir);
  const Plan p = plan_experiment(parse_experiment(exp), {f.dir / "planned", f.dir});
  EXPECT_EQ(listing(f.dir), before);
  ASSERT_EQ(p.files.size(), 1u);  // b's override: written by the executor, not by planning
  EXPECT_EQ(p.files[0].path.parent_path(), f.dir / "planned" / "configs");
  EXPECT_NE(p.files[0].text.find("modality: lidar"), std::string::npos) << p.files[0].text;
  EXPECT_EQ(p.models[1].config, p.files[0].path);
  EXPECT_EQ(p.stages[5].args[2], p.files[0].path.string());
  EXPECT_EQ(p.models[1].settings, nlohmann::json({{"network.modality", "lidar"}}));
}

// The shipped experiments plan, from the source folder as `hocc run` is used.
TEST(Plan, ShippedExperiments) {
  std::map<std::string, Plan> plans;
  {
    const CwdGuard in(hocc::test::source_dir());
    for (const char* n : {"quick", "smoke", "main_quick", "ablation_modality", "ablation_distortion", "ablation_frames",
                          "ablation_frames_odo0", "ablation_frames_odo3", "bench_main", "bench_ablation_modality",
                          "bench_ablation_distortion", "bench_ablation_frames"})
      plans[n] = plan_experiment(parse_experiment(std::string("configs/experiments/") + n + ".yaml"));
  }
  EXPECT_EQ(names(plans["quick"]),
            (std::vector<std::string>{"simulate", "annotate", "train", "predict", "eval", "gate", "report"}));
  EXPECT_EQ(plans["quick"].stages[0].out.parent_path(), "out/quick");
  EXPECT_EQ(plans["quick"].stages[0].cwd, fs::path(hocc::test::source_dir()));
  EXPECT_EQ(plans["smoke"].stages[2].args.back(), "3");  // --max-steps 3
  EXPECT_EQ(plans["ablation_modality"].files.size(), 2u);
  EXPECT_EQ(plans["ablation_frames"].models.size(), 4u);
  // main_quick's camera-only baselines start from its camera pretraining; the ablations that take
  // its stages through `base:` do not run it.
  const auto mq = names(plans["main_quick"]);
  EXPECT_EQ(std::count(mq.begin(), mq.end(), "pretrain[camera]"), 1);
  size_t started = 0;
  for (const PlannedModel& m : plans["main_quick"].models) started += m.init_from == "camera";
  EXPECT_EQ(started, 4u);
  const auto am = names(plans["ablation_modality"]);
  EXPECT_EQ(std::count(am.begin(), am.end(), "pretrain[camera]"), 0);
  // The pose-error study: its own dataset, the frames ablation's models and findings.
  for (const char* n : {"ablation_frames_odo0", "ablation_frames_odo3"}) {
    EXPECT_NE(plans[n].stages[0].hash, plans["quick"].stages[0].hash) << n;
    EXPECT_EQ(plans[n].models.size(), 4u) << n;
    EXPECT_EQ(plans[n].findings.size(), 3u) << n;
  }
  // The bench profile: 3 seeds of every learned model, one of each reference; the ablations share
  // its dataset and its HumanoidOcc runs (every seed).
  EXPECT_EQ(plans["bench_main"].models.size(), 8u * 3 + 2);
  EXPECT_EQ(plans["bench_main"].stages[0].out.parent_path(), "out/bench");
  EXPECT_NE(plans["bench_main"].stages[0].hash, plans["quick"].stages[0].hash);
  auto stage_keys = [&](const char* n) {
    std::set<std::string> k;
    for (const Stage& s : plans[n].stages) k.insert(s.hash);
    return k;
  };
  const auto bench_keys = stage_keys("bench_main");
  for (const char* n : {"bench_ablation_modality", "bench_ablation_distortion", "bench_ablation_frames"}) {
    EXPECT_EQ(plans[n].stages[0].hash, plans["bench_main"].stages[0].hash) << n;
    size_t shared = 0;
    for (const Stage& s : plans[n].stages) shared += s.kind == "train" && bench_keys.count(s.hash);
    EXPECT_EQ(shared, 3u) << n << ": the three seeds of humanoidocc_small";
  }
  // The experiments sharing out/quick share the dataset and the main model.
  for (const char* n : {"main_quick", "ablation_modality", "ablation_distortion", "ablation_frames"}) {
    EXPECT_EQ(plans[n].stages[0].hash, plans["quick"].stages[0].hash) << n;
    EXPECT_EQ(plans[n].stages[1].hash, plans["quick"].stages[1].hash) << n;
    bool shares_model = false;
    for (const Stage& s : plans[n].stages) shares_model = shares_model || s.hash == plans["quick"].stages[2].hash;
    EXPECT_TRUE(shares_model) << n;
  }
}

// `seeds:` trains each model once per seed: the config's own seed keeps its text, and so the
// cache of a run without `seeds:`; the others get the seed written in; an entry's own `seeds:`
// replaces the list; the gate and the ablations name the entry and get its first seed.
TEST(Plan, SlurmResourcesAreEachKindsOverTheDefaultsAndNotInTheKeys) {
  const Files f("slurm");
  const std::string body =
      "name: s\nout_dir: DIR/out\nstages:\n  simulate: {config: DIR/data.yaml}\n"
      "  train: {config: DIR/model.yaml}\n  predict: {}\n";
  const Plan plain = plan_experiment(parse_experiment(f.experiment("plain", body)), {});
  const Plan p = plan_experiment(
      parse_experiment(f.experiment("res", body + "slurm:\n  default: {cpus: 2, mem: 4G, time: '1:00:00'}\n"
                                                  "  train: {cpus: 8, mem: 16G, gres: 'gpu:1'}\n")),
      {});
  ASSERT_EQ(p.stages.size(), 3u);
  EXPECT_EQ(p.stages[0].sbatch, (std::vector<std::string>{"--cpus-per-task=2", "--mem=4G", "--time=1:00:00"}));
  EXPECT_EQ(p.stages[1].sbatch,
            (std::vector<std::string>{"--cpus-per-task=8", "--gres=gpu:1", "--mem=16G", "--time=1:00:00"}));
  EXPECT_EQ(p.stages[2].sbatch, p.stages[0].sbatch);
  for (size_t i = 0; i < p.stages.size(); ++i) {
    EXPECT_EQ(p.stages[i].hash, plain.stages[i].hash) << "resources changed the key of " << p.stages[i].name;
    EXPECT_TRUE(plain.stages[i].sbatch.empty());
  }
}

TEST(Plan, AShardedEvaluationIsItsShardsAndAMergeIntoTheSameResult) {
  const Files f("shards");
  const std::string body =
      "name: s\nout_dir: DIR/out\nstages:\n  simulate: {config: DIR/data.yaml}\n"
      "  train: {config: DIR/model.yaml}\n  predict: {}\n  eval: {preset: humanoid";
  const Plan one = plan_experiment(parse_experiment(f.experiment("one", body + "}\n")), {});
  const Plan three = plan_experiment(parse_experiment(f.experiment("three", body + ", shards: 3}\n")), {});
  ASSERT_EQ(one.stages.size(), 4u);
  ASSERT_EQ(three.stages.size(), 7u);
  const Stage& merge = three.stages.back();
  EXPECT_EQ(merge.kind, "merge");
  EXPECT_EQ(merge.name, "eval");
  EXPECT_EQ(merge.out, one.stages.back().out) << "the merged result is the unsharded result file";
  EXPECT_EQ(merge.hash, one.stages.back().hash);
  EXPECT_EQ(merge.deps, (std::vector<size_t>{3, 4, 5}));
  for (int k = 0; k < 3; ++k) {
    const Stage& s = three.stages[size_t(3 + k)];
    EXPECT_EQ(s.kind, "eval");
    EXPECT_EQ(s.name, "eval.shard" + std::to_string(k));
    EXPECT_EQ(s.deps, (std::vector<size_t>{2}));
    const auto at = std::find(s.args.begin(), s.args.end(), "--shard");
    ASSERT_NE(at, s.args.end());
    EXPECT_EQ(*(at + 1), std::to_string(k) + "/3");
    EXPECT_EQ(merge.args[size_t(1 + k)], s.out.string());
  }
  EXPECT_EQ(merge.args.back(), merge.out.string());
  EXPECT_NE(error_of([&] {
              parse_experiment(f.experiment("zero", body + ", shards: 0}\n"));
            }).find("stages.eval.shards: expected 1..256"),
            std::string::npos);
}

TEST(Plan, SeedsTrainEachModelOncePerSeed) {
  const Files f("seeds");
  const std::string plain = f.two_models();
  std::string text = read_file(plain);
  text.replace(text.find("stages:"), 7, "seeds: [1, 0, 2]\nstages:");
  text.replace(text.find("main: false,"), 12, "main: false, seeds: [5],");
  const ExperimentConfig e = parse_experiment(f.experiment("seeded", text));
  ASSERT_EQ(e.models.size(), 4u);
  EXPECT_EQ(e.models[0].name, "a");  // seed 1 is model.yaml's own
  EXPECT_EQ(e.models[1].name, "a-s0");
  EXPECT_EQ(e.models[2].name, "a-s2");
  EXPECT_EQ(e.models[3].name, "b");
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(e.models[i].group, "a");
  EXPECT_EQ(e.models[3].seed, 5);
  EXPECT_FALSE(e.models[0].overridden);
  EXPECT_NE(e.models[1].config_text.find("seed: 0"), std::string::npos) << e.models[1].config_text;
  EXPECT_NE(e.models[3].config_text.find("seed: 5"), std::string::npos) << e.models[3].config_text;
  EXPECT_NE(e.models[3].config_text.find("modality: lidar"), std::string::npos) << e.models[3].config_text;
  const Plan seeded = plan_experiment(e, {{}, f.dir});
  const Plan unseeded = plan_experiment(parse_experiment(plain), {{}, f.dir});
  const auto k = keys(seeded), k0 = keys(unseeded);
  EXPECT_EQ(k.at("train[a]"), k0.at("train[a]"));  // the own seed's cache is shared
  EXPECT_EQ(k.at("gate"), k0.at("gate"));          // the gate checks the first seed
  EXPECT_NE(k.at("train[a-s0]"), k.at("train[a-s2]"));
  EXPECT_EQ(k.count("eval[a-s2]"), 1u);
  EXPECT_EQ(seeded.models[2].group, "a");
  EXPECT_EQ(seeded.models[2].seed, 2);
  EXPECT_EQ(seeded.files.size(), 3u);  // a-s0, a-s2 and b's seeded override
  // The manifest has one row per entry, with every seed's result under seed_results.
  for (const PlannedFile& pf : seeded.files) write_file_atomically(pf.path, pf.text);
  for (const PlannedModel& m : seeded.models) write_file_atomically(m.result, "{}");
  const nlohmann::json man = make_manifest(seeded, nlohmann::json::object());
  ASSERT_EQ(man["runs"].size(), 2u) << man.dump(1);
  EXPECT_EQ(man["runs"][0]["name"], "a");
  ASSERT_EQ(man["runs"][0]["seed_results"].size(), 3u);
  EXPECT_EQ(man["runs"][0]["seed_results"][1]["seed"], 0);
  EXPECT_EQ(man["runs"][0]["seed_results"][2]["result"],
            fs::absolute(seeded.models[2].result).lexically_normal().string());
  EXPECT_EQ(man["runs"][0]["seed"], 1);
  EXPECT_FALSE(man["runs"][1].contains("seed_results"));  // b: one seed
  EXPECT_EQ(man["runs"][1]["seed"], 5);
  // Errors name the key.
  for (const auto& [bad, msg] :
       std::vector<std::pair<std::string, std::string>>{{"seeds: [1, 1]\n", "seeds: seed 1 is listed twice"},
                                                        {"seeds: []\n", "seeds: expected at least one seed"},
                                                        {"seeds: [-1]\n", "seeds: expected seeds >= 0"}}) {
    std::string t = read_file(plain);
    t.replace(t.find("stages:"), 7, bad + "stages:");
    const std::string path = f.experiment("bad_seeds", t);
    try {
      parse_experiment(path);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find(msg), std::string::npos) << err.what();
    }
  }
  write_file_atomically(f.dir / "trainseed.yaml", "model: humanoidocc\ntrain: {seed: 3}\n");
  const std::string ts = f.experiment("ts",
                                      "name: ts\nout_dir: DIR/out\nseeds: [0, 1]\nstages:\n"
                                      "  simulate: {config: DIR/data.yaml}\n  train: {config: DIR/trainseed.yaml}\n");
  EXPECT_THROW(parse_experiment(ts), InputError);
}

// `pretrain:` runs on data of their own and starts the models that name it: its stages come
// before the models', a model's config gets train.init_from set to its run, and the model's key
// covers the pretraining's (a changed pretraining re-trains what starts from it, nothing else).
TEST(Plan, APretrainingStartsTheModelsThatNameIt) {
  const Files f("pretrain");
  write_file_atomically(f.dir / "more.yaml", "seed: 8\n");
  write_file_atomically(f.dir / "pre.yaml", "model: bevdet\nseed: 2\nloss: {focal: 0.0}\n");
  auto text = [&](const std::string& pre_data, const std::string& pre_model) {
    return "name: pt\nout_dir: DIR/out\nseeds: [0, 1]\nstages:\n"
           "  simulate: {config: DIR/data.yaml}\n  annotate: {poses: gt}\n"
           "  pretrain:\n    - {name: cam, data: DIR/" +
           pre_data + ", config: DIR/" + pre_model +
           ", blocks: [image_backbone], freeze: true}\n"
           "  models:\n"
           "    - {name: a, config: DIR/model.yaml, init_from: cam}\n"
           "    - {name: b, config: DIR/model.yaml, seeds: [1]}\n"
           "  predict: {split: val}\n  eval: {preset: humanoid}\n  report: {}\n";
  };
  const ExperimentConfig e = parse_experiment(f.experiment("pt", text("more.yaml", "pre.yaml")));
  ASSERT_EQ(e.pretrain.size(), 1u);
  EXPECT_EQ(e.models[0].init_from, "cam");
  EXPECT_EQ(e.models[1].init_from, "cam");  // a's seed 1
  EXPECT_EQ(e.models[2].init_from, "");
  const Plan p = plan_experiment(e, {{}, f.dir});
  const auto n = names(p);
  auto at = [&](const std::string& s) {
    const auto it = std::find(n.begin(), n.end(), s);
    EXPECT_NE(it, n.end()) << s;
    return size_t(it - n.begin());
  };
  const size_t pre = at("pretrain[cam]"), ta = at("train[a]"), ta1 = at("train[a-s1]"), tb = at("train[b]");
  EXPECT_LT(at("simulate[pretrain:cam]"), at("annotate[pretrain:cam]"));
  EXPECT_LT(at("annotate[pretrain:cam]"), pre);
  EXPECT_LT(pre, ta);
  const Stage& ps = p.stages[pre];
  EXPECT_EQ(ps.kind, "train");
  EXPECT_EQ(ps.deps, std::vector<size_t>{at("annotate[pretrain:cam]")});
  EXPECT_NE(p.stages[at("simulate[pretrain:cam]")].out, p.dataset) << "its own data";
  for (const size_t t : {ta, ta1}) {
    const Stage& s = p.stages[t];
    EXPECT_NE(std::find(s.deps.begin(), s.deps.end(), pre), s.deps.end()) << s.name;
    EXPECT_NE(std::find(s.inputs.begin(), s.inputs.end(), ps.out.string()), s.inputs.end()) << s.name;
  }
  EXPECT_EQ(std::find(p.stages[tb].deps.begin(), p.stages[tb].deps.end(), pre), p.stages[tb].deps.end());
  // a's generated config: model.yaml with train.init_from = the pretraining's run.
  const auto file_of = [&](const PlannedModel& m) {
    for (const PlannedFile& pf : p.files)
      if (pf.path == m.config) return pf.text;
    return std::string();
  };
  const std::string ca = file_of(p.models[0]);
  EXPECT_NE(ca.find("init_from: " + ps.out.string()), std::string::npos) << ca;
  EXPECT_NE(ca.find("past_frames: 2"), std::string::npos) << ca;
  EXPECT_NE(ca.find("init_blocks:\n    - image_backbone"), std::string::npos) << ca;
  EXPECT_NE(ca.find("freeze:\n    - image_backbone"), std::string::npos) << ca;
  EXPECT_NE(file_of(p.models[1]).find("seed: 1"), std::string::npos);
  EXPECT_EQ(file_of(p.models[2]), "") << "b is model.yaml as it is";
  EXPECT_EQ(p.models[0].init_from, "cam");
  // Keys: a differs from the same model without the pretraining; another pretraining config changes
  // the pretraining and a (and their downstream), not b; another out_dir changes no key.
  const Plan other =
      plan_experiment(parse_experiment(f.experiment("pt2", text("more.yaml", "model.yaml"))), {{}, f.dir});
  const std::set<std::string> c = changed(p, other);
  EXPECT_TRUE(c.count("pretrain[cam]") && c.count("train[a]") && c.count("eval[a-s1]") && c.count("report"));
  EXPECT_FALSE(c.count("train[b]") || c.count("simulate[pretrain:cam]") || c.count("simulate"));
  EXPECT_NE(p.stages[ta].hash, p.stages[tb].hash);
  std::string unfrozen = text("more.yaml", "pre.yaml");
  unfrozen.replace(unfrozen.find(", freeze: true"), 14, "");
  const std::set<std::string> cf =
      changed(p, plan_experiment(parse_experiment(f.experiment("pt4", unfrozen)), {{}, f.dir}));
  EXPECT_TRUE(cf.count("train[a]") && !cf.count("pretrain[cam]") && !cf.count("train[b]"));
  const Plan moved = plan_experiment(e, {f.dir / "elsewhere", f.dir});
  EXPECT_EQ(keys(moved), keys(p));
  // A pretraining on the experiment's own data shares its simulate stage.
  const Plan same = plan_experiment(parse_experiment(f.experiment("pt3", text("data.yaml", "pre.yaml"))), {{}, f.dir});
  const auto sn = names(same);
  EXPECT_EQ(std::count(sn.begin(), sn.end(), "simulate[pretrain:cam]"), 0);
  // Its annotation too, even when the experiment's compares fidelity (another key, the same labels).
  std::string fid = text("data.yaml", "pre.yaml");
  fid.replace(fid.find("annotate: {poses: gt}"), 21, "annotate: {poses: gt, fidelity: true}");
  const auto fn = names(plan_experiment(parse_experiment(f.experiment("pt5", fid)), {{}, f.dir}));
  EXPECT_EQ(std::count(fn.begin(), fn.end(), "annotate[pretrain:cam]"), 0);
  std::string odo = text("data.yaml", "pre.yaml");
  odo.replace(odo.find("config: DIR/pre.yaml"), 20, "config: DIR/pre.yaml, poses: odometry");
  EXPECT_NE(error_of([&] {
              parse_experiment(f.experiment("pt6", odo));
            }).find("stages.pretrain[0].poses: its data is the experiment's"),
            std::string::npos);
  EXPECT_EQ(same.stages[0].name, "simulate");
  // The report marks the runs that started from it.
  for (const PlannedFile& pf : p.files) write_file_atomically(pf.path, pf.text);
  for (const PlannedModel& m : p.models) write_file_atomically(m.result, "{}");
  const nlohmann::json man = make_manifest(p, nlohmann::json::object());
  EXPECT_EQ(man["runs"][0]["init_from"], "cam");
  EXPECT_FALSE(man["runs"][1].contains("init_from"));
  // Errors name the key.
  std::string t = text("more.yaml", "pre.yaml");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"init_from: cam", "init_from: nope"},
      {"data: DIR/more.yaml", "data: DIR/less.yaml"},
      {", blocks: [image_backbone]", ""},
  };
  const std::vector<std::string> msg = {"stages.models[0].init_from: 'nope' is not the name of an entry",
                                        "stages.pretrain[0].data: file '",
                                        "stages.pretrain[0].freeze: needs `blocks:`"};
  for (size_t i = 0; i < bad.size(); ++i) {
    std::string s = t;
    s.replace(s.find(bad[i].first), bad[i].first.size(), bad[i].second);
    EXPECT_NE(error_of([&] { parse_experiment(f.experiment("ptbad", s)); }).find(msg[i]), std::string::npos)
        << bad[i].second;
  }
  // An entry no model starts from (inherited through `base:`, say) plans no stage.
  std::string unused = t;
  const std::string ia = "    - {name: a, config: DIR/model.yaml, init_from: cam}\n";
  unused.replace(unused.find(ia), ia.size(), "    - {name: a, config: DIR/model.yaml}\n");
  const auto un = names(plan_experiment(parse_experiment(f.experiment("ptunused", unused)), {{}, f.dir}));
  EXPECT_EQ(std::count(un.begin(), un.end(), "pretrain[cam]"), 0);
  EXPECT_EQ(std::count(un.begin(), un.end(), "simulate[pretrain:cam]"), 0);
  write_file_atomically(f.dir / "own.yaml", "model: humanoidocc\ntrain: {init_from: /x}\n");
  std::string s = t;
  const std::string own = "config: DIR/model.yaml, init_from";
  s.replace(s.find(own), own.size(), "config: DIR/own.yaml, init_from");
  EXPECT_NE(error_of([&] {
              parse_experiment(f.experiment("ptown", s));
            }).find("stages.models[0].init_from: the model config sets train.init_from"),
            std::string::npos);
}

TEST(Parse, ErrorsNameTheFileAndKey) {
  const Files f("errors");
  const std::string head = "name: x\nout_dir: DIR/out\nstages:\n  simulate: {config: DIR/data.yaml}\n";
  const std::string model = "  train: {config: DIR/model.yaml}\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"name: x\nstages:\n  simulat: {}\n", "stages.simulat: unknown stage"},
      {"name: x\nstages:\n  simulate: {config: DIR/nope.yaml}\n", "stages.simulate.config: file '"},
      {"name: x\nstages:\n  simulate: {config: DIR/data.yaml, seed: 1}\n", "stages.simulate.seed: unknown key"},
      {"name: x\nstages:\n  annotate: {}\n", "stages.annotate: the annotate stage needs a simulate stage"},
      {head + "  annotate: {fidelity_stride: 0}\n", "stages.annotate.fidelity_stride: expected a positive"},
      {head + model + "  models: []\n", "stages.models: give either one `train` stage or a `models` list"},
      {head + "  models:\n    - {name: 'a b', config: DIR/model.yaml}\n", "stages.models[0].name: expected 1-64"},
      {head + "  models:\n    - {name: ../up, config: DIR/model.yaml}\n", "stages.models[0].name: expected 1-64"},
      {head + "  models:\n    - {name: a, config: DIR/model.yaml}\n    - {name: a, config: DIR/model.yaml}\n",
       "stages.models[1].name: run name 'a' is used twice"},
      {head + model + "  max_steps: 1\n", "stages.max_steps: unknown stage"},
      {head + "  train: {config: DIR/model.yaml, max_steps: -1}\n", "stages.train.max_steps: expected a number"},
      {head + "  eval: {}\n", "stages.eval: the eval stage needs a predict stage"},
      {head + model + "  predict: {}\n  gate: {config: DIR/gate.yaml, baseline: DIR/baseline.json}\n",
       "stages.gate: the gate stage needs an eval stage"},
      {head + model + "  predict: {}\n  eval: {}\n  gate: {config: DIR/gate.yaml, baseline: DIR/b.json, run: model}\n",
       "stages.gate.baseline: file '"},
      {head + model +
           "  predict: {}\n  eval: {}\n  gate: {config: DIR/gate.yaml, baseline: DIR/baseline.json, run: m}\n",
       "stages.gate.run: 'm' is not the name of a model"},
      {head + model + "ablations:\n  - {name: ../../x, variable: v, runs: [model]}\n",
       "ablations[0].name: expected 1-64 letters"},
      {head + model + "ablations:\n  - {name: 'q\"><img src=x>', variable: v, runs: [model]}\n",
       "ablations[0].name: expected 1-64 letters"},
      {head + model + "ablations:\n  - {name: a, variable: v, runs: [modle]}\n",
       "ablations[0].runs: 'modle' is not the name of a model"},
      {head + "  report: {title: x}\n", "stages.report.title: unknown key"},
      {head + model + "findings:\n  - {claim: c, better: model, worse: nope}\n",
       "findings[0].worse: 'nope' is not the name of a model"},
      {head + model + "findings:\n  - {claim: c, better: model, worse: model}\n",
       "findings[0].worse: a run is compared with itself"},
      {head + "slurm:\n  trian: {cpus: 2}\n", "slurm.trian: expected default or a stage kind"},
      {head + "slurm:\n  train: {cpus: 0}\n", "slurm.train.cpus: expected 1..1024"},
      {head + "slurm:\n  train: {mem: '8 G'}\n", "slurm.train.mem: '8 G' is not a Slurm value"},
      {head + "slurm:\n  default: {gpus: 1}\n", "slurm.default.gpus: unknown key"},

      {head + "extra: 1\n", "extra: unknown key"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = f.experiment("case" + std::to_string(i), cases[i].first);
    try {
      parse_experiment(path);
      ADD_FAILURE() << "accepted:\n" << cases[i].first;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(cases[i].second), std::string::npos) << what;
    }
  }
  EXPECT_FALSE(fs::exists(f.dir / "out"));
}
