// hocc model-info --config configs/models/<name>.yaml [--data DATASET]: parameters and forward
// GFLOPs per block on one synthetic frame. Registered only when the runner library is built.
#include <cstdio>

#include "eval/commands.h"

#if HOCC_HAVE_RUNNER
#include "eval/runner/runner.h"
#endif

namespace hocc::cli {

void register_model_info(CLI::App& app, CommandContext& ctx) {
#if HOCC_HAVE_RUNNER
  auto* cmd = app.add_subcommand("model-info", "Parameters and forward GFLOPs per block of a model config");
  struct Opts {
    std::string config, data, classes = "home";
    int64_t points = 20000;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Model config (configs/models/*.yaml)")->required();
  cmd->add_option("--data", o->data,
                  "Dataset whose grid, classes and rig to use (default: humanoid grid, "
                  "configs/rig/humanoid_head.yaml)");
  cmd->add_option("--classes", o->classes, "Built-in class set when --data is not given")->capture_default_str();
  cmd->add_option("--points", o->points, "LiDAR points of the synthetic frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([o, &ctx]() {
    std::fputs(runner::model_info_report(o->config, o->data, o->classes, o->points).c_str(), stdout);
    ctx.exit_code = 0;
  });
#else
  (void)app;
  (void)ctx;
#endif
}

}  // namespace hocc::cli
