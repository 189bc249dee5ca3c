// Where the stages of `hocc run` and of `hocc eval --shards` run: the options the two commands
// share (--executor local|slurm, --partition, --slurm-opt) and the launcher they choose
// (eval/experiment/executor.h, slurm.h).
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "eval/experiment/executor.h"

namespace hocc::cli {

struct ExecutorArgs {
  std::string executor = "local";  ///< local | slurm
  std::string partition;
  std::vector<std::string> slurm_opts;  ///< KEY=VALUE, as given
};

/// Adds --executor, --partition and --slurm-opt to `cmd`; `what` names what runs ("stages").
void add_executor_options(CLI::App* cmd, ExecutorArgs& a, const std::string& what);

/// nullptr for the local executor (the StageExecutor's child processes), else a Slurm launcher
/// whose lines start with `tag`. InputError for --partition or --slurm-opt without --executor
/// slurm, for a bad --slurm-opt and when sbatch is missing.
std::shared_ptr<experiment::Launcher> make_launcher(const ExecutorArgs& a, const std::string& tag);

}  // namespace hocc::cli
