#include "eval/executor_options.h"

#include "core/error.h"
#include "eval/experiment/slurm.h"

namespace hocc::cli {

void add_executor_options(CLI::App* cmd, ExecutorArgs& a, const std::string& what) {
  cmd->add_option("--executor", a.executor, "Where " + what + " run: local (child processes, one at a time) or slurm")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  cmd->add_option("--partition", a.partition, "Slurm partition (--executor slurm; default: the cluster's)");
  cmd->add_option("--slurm-opt", a.slurm_opts, "An sbatch option as KEY=VALUE, e.g. time=2:00:00 (repeatable)");
}

std::shared_ptr<experiment::Launcher> make_launcher(const ExecutorArgs& a, const std::string& tag) {
  if (a.executor != "slurm") {
    if (!a.partition.empty() || !a.slurm_opts.empty())
      throw InputError("--partition and --slurm-opt need --executor slurm");
    return nullptr;
  }
  experiment::SlurmOptions so;
  so.partition = a.partition;
  so.sbatch = experiment::sbatch_options(a.slurm_opts);
  so.tag = tag;
  return std::make_shared<experiment::SlurmLauncher>(so);
}

}  // namespace hocc::cli
