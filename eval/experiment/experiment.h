// Experiments of `hocc run` (docs/EXPERIMENTS.md): an experiment file read and checked, then
// planned into the ordered chain of hocc subcommands that runs it (simulate, annotate, train,
// predict, eval, gate, report; one train / predict / eval per model of a `models:` list).
//
// A stage's output lives in OUT_DIR/<kind>-<hash>: the hash (cache key) covers the stage's
// options, the text of the config files it reads and the keys of the stages it depends on, so
// experiments that share OUT_DIR share their stages. The code is not in the key: the executor
// compares the build that made a cached stage with the running one (executor.h).
//
// Reading and planning are separate so that every error in the file is raised before anything
// runs, and so that a plan can be handed to another executor (a batch system) as it is: neither
// writes a file; the files a plan needs before its first stage are in Plan::files.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hocc::experiment {

/// The `simulate` stage: the data config, by path and text.
struct SimulateSpec {
  std::string config;       ///< path as written in the experiment (relative to the working folder)
  std::string config_text;  ///< the file's text, its `base:` merged in (part of the cache key)
};

/// The `annotate` stage (options of `hocc annotate`).
struct AnnotateSpec {
  std::string poses = "gt";  ///< gt | odometry
  bool fidelity = false;     ///< also compare with the simulator's true surfaces
  int fidelity_stride = 6;   ///< every n-th frame is compared (>= 1)
};

/// One model: the `train` stage, or an entry of `models:`; with `seeds:`, one per seed of the entry.
struct ModelSpec {
  std::string name;         ///< run name: the config's file stem for `train`, else `name:`; "<group>-s<seed>"
                            ///< for every seed of `seeds:` but the first
  std::string group;        ///< the entry's name (== name without seeds): its row in the report
  int seed = -1;            ///< the training seed set by `seeds:` (the config's `seed`), -1 without `seeds:`
  std::string config;       ///< the model config the experiment names (path as written)
  std::string config_text;  ///< what `hocc train` reads: that file's text, or with `override` merged in
  bool overridden = false;  ///< config_text is generated (planned as OUT_DIR/configs/<name>-<hash>.yaml)
  bool main = true;         ///< a row of the report's main table; the gate checks the first main model
  int max_steps = 0;        ///< --max-steps of `hocc train`; 0: as the model config says
  std::string init_from;    ///< the `pretrain:` entry whose run starts this training (train.init_from
                            ///< set by the planner); empty: none
  nlohmann::json settings = nlohmann::json::object();  ///< ablation variables: override leaves + `settings`
};

/// One entry of `pretrain:`: a training on a dataset of its own whose run starts the models that
/// name it (`init_from:`), e.g. a camera branch pretrained on more simulated homes.
struct PretrainSpec {
  std::string name;   ///< the entry's name, which models' `init_from:` give
  SimulateSpec data;  ///< its data config: simulated, then annotated with `poses`
  std::string poses = "gt";
  std::string config;               ///< its model config (path as written)
  std::string config_text;          ///< that file's text, its `base:` merged in (part of the cache key)
  int max_steps = 0;                ///< --max-steps of its `hocc train`; 0: as the config says
  std::vector<std::string> blocks;  ///< the top-level blocks models take from it (train.init_blocks); empty: all
  bool freeze = false;              ///< models keep those blocks as pretrained (train.freeze = blocks)
};

/// The `gate` stage: gate config and baseline result, by path and text.
struct GateSpec {
  std::string config, config_text;
  std::string baseline, baseline_text;
  size_t model = 0;  ///< index into ExperimentConfig::models of the gated model
};

/// An experiment file, read and checked.
struct ExperimentConfig {
  std::string path;  ///< the experiment file as given to parse_experiment (printed, not resolved)
  std::string name;
  std::string out_dir;  ///< `out_dir`; default out/<name>
  std::optional<SimulateSpec> simulate;
  std::optional<AnnotateSpec> annotate;
  std::vector<PretrainSpec> pretrain;        ///< `pretrain:` trainings that start models (docs/EXPERIMENTS.md)
  std::vector<ModelSpec> models;             ///< empty: no training
  std::optional<std::string> predict_split;  ///< set when there is a predict stage
  std::optional<std::string> eval_preset;    ///< set when there is an eval stage
  int eval_shards = 1;                       ///< `eval: {shards: N}`: N `hocc eval --shard` stages and a merge
  std::vector<int> seeds;                    ///< `seeds:`: each model trained with each (empty: the configs' own)
  std::optional<GateSpec> gate;
  bool has_ablations = false;                          ///< an `ablations:` list is present (even empty)
  nlohmann::json ablations = nlohmann::json::array();  ///< [{name, title, variable, runs}] (docs/REPORT.md)
  /// `findings:` [{claim, better, worse, metrics, report}]: orderings the report checks (docs/REPORT.md)
  nlohmann::json findings = nlohmann::json::array();
  bool report = false;
  /// `slurm:` resources of the jobs of --executor slurm, as sbatch options, by stage kind
  /// ("default" for the kinds not named); e.g. train -> {"--cpus-per-task=8", "--mem=16G"}.
  std::map<std::string, std::vector<std::string>> slurm;
};

/// Reads an experiment file strictly (hocc::ConfigNode): unknown stages and keys, a stage without
/// the stage it needs, a missing config file, a bad override or a run name that is not a model of
/// the experiment are InputErrors naming the file and key. Reads the config files it names
/// (paths relative to the working folder); writes nothing.
ExperimentConfig parse_experiment(const std::string& path);

struct PlanOptions {
  std::filesystem::path out_dir;  ///< replaces the experiment's out_dir when not empty (--out-dir)
  std::filesystem::path cwd;      ///< working folder of the stages; empty: the current one
};

/// One stage: a hocc subcommand with everything an executor needs to run it on its own.
struct Stage {
  std::string name;                 ///< "train", or "train[lidar_only]" when there are several models
  std::string kind;                 ///< the subcommand: simulate, annotate, train, predict, eval, gate, report
                                    ///< (a `pretrain:` entry is a train stage named "pretrain[<name>]")
  std::vector<std::string> args;    ///< its arguments, subcommand first, without the program
  std::filesystem::path cwd;        ///< working folder (relative paths in args are relative to it)
  std::vector<std::string> inputs;  ///< files and folders it reads (configs, upstream outputs), as in args
  std::filesystem::path out;        ///< folder or file it produces; for annotate the marker in the dataset
  std::filesystem::path done;       ///< marker written when it succeeds: JSON {stage, seconds, build}
  std::filesystem::path log;        ///< for executors that capture output (the local one leaves it on the terminal)
  std::string hash;                 ///< cache key: 12 hex digits of FNV-1a over options, texts, upstream keys
  std::vector<size_t> deps;         ///< indices into Plan::stages of the stages whose keys this key covers
  bool keep_output = false;         ///< not removed before a re-run (annotate writes into the dataset)
  bool exit1_is_verdict = false;    ///< gate: exit status 1 is a regression found, not a failure
  bool needs_manifest = false;      ///< report: Plan::manifest is written (manifest.h) just before it runs
  /// A stage that can continue an interrupted run of itself (train): when `resume_from` exists
  /// in its output, the output is kept and `resume_args` are appended (train: --resume).
  std::filesystem::path resume_from;
  std::vector<std::string> resume_args;
  /// sbatch options for its job under --executor slurm (ExperimentConfig::slurm); not in the key.
  std::vector<std::string> sbatch;
};

/// A file the plan needs before its first stage runs (a model config with an override).
struct PlannedFile {
  std::filesystem::path path;
  std::string text;
};

/// Where one model's outputs go (for the manifest).
struct PlannedModel {
  std::string name;
  std::string group;             ///< ModelSpec::group: the seeds of one entry share it
  int seed = -1;                 ///< ModelSpec::seed
  std::filesystem::path config;  ///< the config `hocc train` reads (generated when overridden)
  bool main = true;
  std::string init_from;  ///< ModelSpec::init_from
  nlohmann::json settings = nlohmann::json::object();
  std::filesystem::path run_dir, pred_dir, result;  ///< empty when there is no such stage
};

/// The stages of an experiment in the order they run (each after the stages it depends on).
struct Plan {
  std::string experiment;  ///< ExperimentConfig::path
  std::string name;
  std::filesystem::path out_dir;
  std::vector<Stage> stages;
  std::vector<PlannedFile> files;  ///< written (when changed) before the first stage
  // What the report's manifest describes (manifest.h); empty paths when there is no such stage.
  std::string data_config;
  std::vector<PlannedModel> models;
  nlohmann::json ablations = nlohmann::json::array();
  nlohmann::json findings = nlohmann::json::array();
  std::filesystem::path dataset, fidelity, gate, manifest;
};

/// A large evaluation alone (`hocc eval --shards N`): N `hocc eval --shard i/N` stages side by
/// side and their `hocc merge` into `out`.
struct ShardedEval {
  std::vector<std::string> eval_args;  ///< "eval" and its options, without --shard and --out
  std::vector<std::string> inputs;     ///< the ground truth and predictions, as in eval_args
  std::filesystem::path out;           ///< the merged result file
  std::filesystem::path work_dir;      ///< the shards' results, logs and markers
  std::filesystem::path cwd;           ///< working folder of the stages; empty: this process's
  int shards = 2;
  std::vector<std::string> sbatch;  ///< sbatch options of every job
};
Plan plan_sharded_eval(const ShardedEval& s);

/// Plans the stages of an experiment. Reads and writes no file; the same experiment and options
/// always give the same plan (stage folders and keys are stable across versions: caches stay valid).
Plan plan_experiment(const ExperimentConfig& exp, const PlanOptions& opt = {});

}  // namespace hocc::experiment
