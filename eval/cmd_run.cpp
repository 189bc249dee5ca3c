// hocc run --config EXPERIMENT.yaml: the whole loop (simulate, annotate, train, predict, eval,
// gate, report) as a chain of hocc subcommands, each cached by a hash of its inputs
// (docs/EXPERIMENTS.md). The experiment is read and planned by eval/experiment/experiment.h and
// run by its executor (eval/experiment/executor.h), with stages as child processes here or as
// Slurm jobs (--executor slurm, eval/experiment/slurm.h); this file is the command line.
//
// Prints the path of the report (or of the last stage's output) last, on stdout. Exit status:
// 0; 1 when the gate failed (the report is still written); a failed stage's own status; 2 for
// bad input.
#include <cstdio>

#include "eval/commands.h"
#include "eval/executor_options.h"
#include "eval/experiment/executor.h"
#include "eval/experiment/experiment.h"

namespace hocc::cli {

void register_run(CLI::App& app, CommandContext& ctx) {
  auto* cmd =
      app.add_subcommand("run",
                         "Run an experiment end to end (simulate, annotate, train, predict, eval, gate, report), "
                         "reusing cached stages");
  struct Opts {
    std::string config;
    std::string out_dir;
    bool force = false;
    bool reuse_stale = false;
    ExecutorArgs where;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Experiment YAML (configs/experiments/*.yaml)")->required();
  cmd->add_flag("--force", o->force, "Re-run every stage even when its cached output exists");
  cmd->add_flag(
      "--reuse-stale-cache", o->reuse_stale,
      "Reuse cached stages made by another hocc build (by default they are re-run: other code may give other output)");
  cmd->add_option("--out-dir", o->out_dir, "Override the experiment's out_dir");
  add_executor_options(cmd, o->where, "stages");
  CLI::App* root = &app;
  cmd->callback([o, &ctx, root]() {
    // Every error in the file is raised here, before anything is written.
    const experiment::Plan plan =
        experiment::plan_experiment(experiment::parse_experiment(o->config), {o->out_dir, {}});
    experiment::RunOptions lo;
    lo.force = o->force;
    lo.reuse_stale = o->reuse_stale;
    // Stages whose subcommand this build leaves out (no runner without libtorch) end the chain.
    lo.available = [root](const std::string& sub) {
      for (const auto* s : root->get_subcommands({}))
        if (s->get_name() == sub) return true;
      return false;
    };
    const std::shared_ptr<experiment::Launcher> launcher = make_launcher(o->where, lo.tag);
    const experiment::RunResult r = experiment::StageExecutor(lo, launcher).run(plan);
    ctx.exit_code = r.status;
    if (r.stage_failed) return;
    std::printf("%s\n", r.output.c_str());
  });
}

}  // namespace hocc::cli
