// hocc predict --run RUN_DIR --data DATASET --split val --out PRED_DIR [--torchscript FILE]
// (docs/TRAINING.md). Registered only when the runner library (libtorch) is part of the build.
#include <cstdio>

#include "eval/commands.h"

#if HOCC_HAVE_RUNNER
#include "eval/runner/runner.h"
#endif

namespace hocc::cli {

void register_predict(CLI::App& app, CommandContext& ctx) {
#if HOCC_HAVE_RUNNER
  auto* cmd = app.add_subcommand("predict",
                                 "Predict occupancy for a split with a trained run (sequential per clip, "
                                 "with history); writes PRED_DIR/<clip>/<frame>/labels.npz");
  auto o = std::make_shared<runner::PredictOptions>();
  cmd->add_option("--run", o->run, "Run folder of hocc train (config.yaml, model.pt)")->required();
  cmd->add_option("--data", o->data, "Dataset folder")->required();
  cmd->add_option("--split", o->split, "Split to predict")->capture_default_str();
  cmd->add_option("--out", o->out, "Prediction folder (replaced when complete)")->required();
  cmd->add_option("--torchscript", o->torchscript,
                  "TorchScript module standing in for the network (input contract: docs/TRAINING.md)");
  cmd->callback([o, &ctx]() {
    runner::predict(*o);
    std::printf("%s\n", o->out.c_str());
    ctx.exit_code = 0;
  });
#else
  (void)app;
  (void)ctx;
#endif
}

}  // namespace hocc::cli
