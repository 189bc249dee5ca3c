// hocc run --config EXPERIMENT.yaml: the whole loop (simulate, annotate, train, predict, eval,
// gate, report) as a chain of hocc subcommands, each cached by a hash of its inputs
// (docs/EXPERIMENTS.md). The experiment is read and planned by eval/experiment/experiment.h and
// run by its executor (eval/experiment/executor.h), with stages as child processes here or as
// Slurm jobs (--executor slurm, eval/experiment/slurm.h); this file is the command line.
//
// --plan prints what a run would do (each stage cached, to run or to resume) and runs nothing.
// Otherwise prints the path of the report (or of the last stage's output) last, on stdout. Exit status:
// 0; 1 when the gate failed (the report is still written); a failed stage's own status; 2 for
// bad input.
#include <cstdio>
#include <string>

#include "eval/commands.h"
#include "eval/executor_options.h"
#include "eval/experiment/executor.h"
#include "eval/experiment/experiment.h"

namespace hocc::cli {

namespace {

// One line per stage (name, what a run would do, the seconds a cached one took, its output, why an
// old output is not reused), then the counts. A run stops before the first stage whose subcommand
// this build lacks: that one and the rest are "absent".
void print_plan(const experiment::Plan& plan, const experiment::RunOptions& lo) {
  experiment::StageExecutor ex(lo);
  int cached = 0, to_run = 0, resumes = 0, absent = 0;
  double cached_s = 0;
  std::printf("%s: %zu stages in %s\n", plan.experiment.c_str(), plan.stages.size(), plan.out_dir.c_str());
  for (const experiment::Stage& g : plan.stages) {
    std::string what = "absent", took, note;
    if (absent == 0 && (!lo.available || lo.available(g.kind))) {
      const experiment::StageStatus st = ex.status(g);
      note = st.note.empty() ? "" : "  (" + st.note + ")";
      if (st.what == experiment::StageStatus::kCached) {
        what = "cached", ++cached;
        if (st.seconds >= 0) cached_s += st.seconds, took = std::to_string(int(st.seconds + 0.5)) + " s";
      } else {
        what = st.what == experiment::StageStatus::kResume ? "resumes" : "runs", ++to_run;
        resumes += st.what == experiment::StageStatus::kResume;
      }
    }
    absent += what == "absent";
    std::printf("  %-30s %-8s %8s  %s%s\n", g.name.c_str(), what.c_str(), took.c_str(), g.out.c_str(), note.c_str());
  }
  std::printf("%d cached (%.1f h when they ran), %d to run (%d resume from a checkpoint)", cached, cached_s / 3600,
              to_run, resumes);
  if (absent) std::printf(", %d not part of this build", absent);
  std::printf("\n");
}

}  // namespace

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
    bool plan_only = false;
    ExecutorArgs where;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Experiment YAML (configs/experiments/*.yaml)")->required();
  cmd->add_flag("--force", o->force, "Re-run every stage even when its cached output exists");
  cmd->add_flag(
      "--reuse-stale-cache", o->reuse_stale,
      "Reuse cached stages made by another hocc build (by default they are re-run: other code may give other output)");
  cmd->add_option("--out-dir", o->out_dir, "Override the experiment's out_dir");
  cmd->add_flag("--plan", o->plan_only,
                "Print each stage as a run would take it (cached, to run, to resume) and run nothing");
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
    if (o->plan_only) {
      print_plan(plan, lo);
      return;
    }
    const std::shared_ptr<experiment::Launcher> launcher = make_launcher(o->where, lo.tag);
    const experiment::RunResult r = experiment::StageExecutor(lo, launcher).run(plan);
    ctx.exit_code = r.status;
    if (r.stage_failed) return;
    std::printf("%s\n", r.output.c_str());
  });
}

}  // namespace hocc::cli
