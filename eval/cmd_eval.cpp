// hocc eval: mIoU / RayIoU of predictions against ground truth (docs/METRICS.md).
//
//   hocc eval --gt GT_ROOT --pred PRED_ROOT [--preset occ3d|humanoid|... | --metric-config FILE]
//             --out RESULT.json [--shard i/N] [--allow-missing] [--threads N]
//   hocc eval ... --out RESULT.json --shards N --work-dir DIR [--executor local|slurm]
//             [--partition P] [--slurm-opt KEY=VALUE ...]
//
// With --shards, the evaluation runs as N `hocc eval --shard i/N` stages (Slurm jobs side by side
// with --executor slurm; child processes one after the other locally) and their exact `hocc
// merge` into RESULT.json; the shards' results, the jobs' logs and markers go to DIR (on a
// cluster: a folder every node sees), never beside RESULT.json. Every run evaluates anew: the
// predictions may have changed in place.
//
// GT_ROOT is a hocc dataset (dataset.yaml; origins from the clip's poses) or an Occ3D-style tree
// GT_ROOT/<clip>/<frame>/labels.npz. Predictions: PRED_ROOT/<clip>/<frame>/labels.npz or
// PRED_ROOT/<clip>/<frame>.npz (key `semantics`). Bad input is an InputError naming the frame
// (exit 2); with --allow-missing such frames are skipped and listed in the result. RESULT.json is
// written atomically at the end, so a failed run leaves nothing behind.
#include <filesystem>
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/commands.h"
#include "eval/evaluate/evaluate.h"
#include "eval/executor_options.h"
#include "eval/experiment/executor.h"
#include "metrics/evaluator.h"

namespace hocc::cli {

namespace {

struct EvalArgs {
  std::string gt, pred, preset, metric_config, out, shard, split;
  bool allow_missing = false;
  int threads = 0;
  int shards = 1;
  std::string work_dir;
  ExecutorArgs where;
};

// --shards N: the plan of N shard stages and their merge, run by the executor of `hocc run`.
void run_sharded(const EvalArgs& a, CommandContext& ctx) {
  namespace fs = std::filesystem;
  if (!a.shard.empty()) throw InputError("--shard and --shards: give one (--shards runs every shard)");
  if (a.work_dir.empty()) throw InputError("--shards " + std::to_string(a.shards) + " needs --work-dir DIR");
  // What every shard would fail on, said once before any job is submitted.
  evaluate::check_eval_roots(a.gt, a.pred);
  experiment::ShardedEval e;
  const auto abs = [](const std::string& p) { return fs::absolute(p).lexically_normal().string(); };
  e.eval_args = {"eval", "--gt", abs(a.gt), "--pred", abs(a.pred)};
  if (!a.preset.empty()) e.eval_args.insert(e.eval_args.end(), {"--preset", a.preset});
  if (!a.metric_config.empty()) e.eval_args.insert(e.eval_args.end(), {"--metric-config", abs(a.metric_config)});
  if (!a.split.empty()) e.eval_args.insert(e.eval_args.end(), {"--split", a.split});
  if (a.allow_missing) e.eval_args.push_back("--allow-missing");
  if (a.threads > 0) e.eval_args.insert(e.eval_args.end(), {"--threads", std::to_string(a.threads)});
  e.inputs = {abs(a.gt), abs(a.pred)};
  e.out = abs(a.out);
  e.work_dir = abs(a.work_dir);
  e.shards = a.shards;
  experiment::RunOptions ro;
  ro.force = true;
  ro.tag = "hocc eval";
  const std::shared_ptr<experiment::Launcher> launcher = make_launcher(a.where, ro.tag);
  const experiment::RunResult r = experiment::StageExecutor(ro, launcher).run(experiment::plan_sharded_eval(e));
  ctx.exit_code = r.status;
  if (r.stage_failed) return;
  std::cout << metrics::format_table(metrics::read_result_file(e.out));
  std::cout << "wrote " << a.out << "\n";
}

void run_eval(const EvalArgs& a, CommandContext& ctx) {
  check_file_target(a.out);  // before the evaluation, not after it
  if (a.shards > 1 || a.where.executor != "local" || !a.work_dir.empty()) return run_sharded(a, ctx);
  evaluate::EvaluateOptions o;
  o.gt = a.gt;
  o.pred = a.pred;
  o.preset = a.preset;
  o.metric_config = a.metric_config;
  o.shard = a.shard;
  o.split = a.split;
  o.allow_missing = a.allow_missing;
  o.threads = a.threads;
  o.verbose = ctx.verbose;
  const nlohmann::json r = evaluate::evaluate_predictions(o);
  write_file_atomically(a.out, r.dump(1) + "\n");
  std::cout << metrics::format_table(r);
  std::cout << "wrote " << a.out << "\n";
}

}  // namespace

void register_eval(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand(
      "eval", "mIoU and RayIoU of predictions against ground truth (exact Occ3D / SparseOcc metrics)");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--gt", a->gt, "Ground truth: hocc dataset or GT_ROOT/<clip>/<frame>/labels.npz")->required();
  cmd->add_option("--pred", a->pred, "Predictions: PRED_ROOT/<clip>/<frame>/labels.npz or <clip>/<frame>.npz")
      ->required();
  cmd->add_option("--preset", a->preset,
                  "Metric preset (configs/metrics/<name>.yaml: occ3d, humanoid, humanoid-rig-lidar); default humanoid "
                  "for a dataset, occ3d otherwise");
  cmd->add_option("--metric-config", a->metric_config, "Metric configuration YAML (docs/METRICS.md)");
  cmd->add_option("--out", a->out, "RESULT.json")->required();
  cmd->add_option("--shard", a->shard, "Evaluate only frames k with k % N == i (i/N); merge with `hocc merge`");
  cmd->add_option("--split", a->split,
                  "With a hocc dataset as --gt: evaluate only this split's clips (train, val, ...; default all)");
  cmd->add_flag("--allow-missing", a->allow_missing,
                "Skip frames with missing / malformed files (counted in the result)");
  add_threads_option(cmd, a->threads, "Ray casting threads");
  cmd->add_option("--shards", a->shards, "Run the evaluation as N shards and merge them (with --work-dir)")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_option("--work-dir", a->work_dir, "With --shards: folder for the shards' results, logs and markers");
  add_executor_options(cmd, a->where, "the shards");
  cmd->callback([a, &ctx]() { run_eval(*a, ctx); });
}

}  // namespace hocc::cli
