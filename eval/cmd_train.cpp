// hocc train --config configs/models/<name>.yaml --data DATASET --out RUN_DIR [--resume] [--max-steps N]
// (docs/TRAINING.md). Registered only when the runner library (libtorch) is part of the build.
#include "eval/commands.h"

#if HOCC_HAVE_RUNNER

#include "eval/runner/runner.h"
#endif

namespace hocc::cli {

void register_train(CLI::App& app, CommandContext& ctx) {
#if HOCC_HAVE_RUNNER
  auto* cmd = app.add_subcommand("train",
                                 "Train a network (AdamW, cosine schedule, continuous-frame) on a dataset's "
                                 "train split; checkpoints in RUN_DIR");
  auto o = std::make_shared<runner::TrainOptions>();
  cmd->add_option("--config", o->config, "Model config (configs/models/*.yaml; its train: section drives training)")
      ->required();
  cmd->add_option("--data", o->data, "Dataset folder (annotated: labels.npz per frame)")->required();
  cmd->add_option("--out", o->out, "Run folder (config.yaml, checkpoint.pt, model.pt, loss.csv, train.json)")
      ->required();
  cmd->add_flag("--resume", o->resume, "Continue the run in --out from its checkpoint.pt");
  cmd->add_option("--max-steps", o->stop_after_step,
                  "Stop (with a checkpoint) after this global step; the schedule keeps its full length")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--split", o->split, "Split to train on")->capture_default_str();
  cmd->callback([o, &ctx]() {
    const runner::TrainResult r = runner::train(*o);
    if (r.interrupted_by) ctx.exit_code = 128 + r.interrupted_by;
  });
#else
  (void)app;
  (void)ctx;
#endif
}

}  // namespace hocc::cli
