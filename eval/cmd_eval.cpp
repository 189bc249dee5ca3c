// hocc eval: mIoU / RayIoU of predictions against ground truth (docs/METRICS.md).
//
//   hocc eval --gt GT_ROOT --pred PRED_ROOT [--preset occ3d|humanoid|... | --metric-config FILE]
//             --out RESULT.json [--shard i/N] [--allow-missing] [--threads N]
//
// GT_ROOT is a hocc dataset (dataset.yaml; origins from the clip's poses) or an Occ3D-style tree
// GT_ROOT/<clip>/<frame>/labels.npz. Predictions: PRED_ROOT/<clip>/<frame>/labels.npz or
// PRED_ROOT/<clip>/<frame>.npz (key `semantics`). Bad input is an InputError naming the frame
// (exit 2); with --allow-missing such frames are skipped and listed in the result. RESULT.json is
// written atomically at the end, so a failed run leaves nothing behind.
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "eval/commands.h"
#include "eval/evaluate/evaluate.h"

namespace hocc::cli {

namespace {

struct EvalArgs {
  std::string gt, pred, preset, metric_config, out, shard, split;
  bool allow_missing = false;
  int threads = 0;
};

void run_eval(const EvalArgs& a, CommandContext& ctx) {
  check_file_target(a.out);  // before the evaluation, not after it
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
  cmd->callback([a, &ctx]() { run_eval(*a, ctx); });
}

}  // namespace hocc::cli
