// The `hocc` CLI: each subcommand lives in its own eval/cmd_<name>.cpp and registers itself here.
//
// A command adds a CLI11 subcommand to `app` and sets its callback. The callback does the work
// and stores its exit status in ctx.exit_code (0 = success). Errors from bad input are thrown
// as hocc::InputError; main() prints them on one line and exits with status 2.
#pragma once

#include <CLI/CLI.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "core/parallel.h"

namespace hocc::cli {

/// The non-empty items of a comma-separated option value ("a,b,,c" -> a, b, c).
inline std::vector<std::string> split_comma_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// A --threads option: 0 = every core, at most kMaxThreads.
inline CLI::Option* add_threads_option(CLI::App* cmd, int& threads, const std::string& what) {
  return cmd->add_option("--threads", threads, what + " (0 = all cores)")
      ->check(CLI::Range(0, kMaxThreads))
      ->capture_default_str();
}

struct CommandContext {
  int exit_code = 0;
  bool verbose = false;
};

void register_info(CLI::App& app, CommandContext& ctx);          // hocc info DATASET
void register_simulate(CLI::App& app, CommandContext& ctx);      // hocc simulate --config C --out DIR
void register_annotate(CLI::App& app, CommandContext& ctx);      // hocc annotate --data DATASET
void register_eval(CLI::App& app, CommandContext& ctx);          // hocc eval --gt GT --pred PRED --out RESULT.json
void register_merge(CLI::App& app, CommandContext& ctx);         // hocc merge RESULT... --out MERGED.json
void register_run(CLI::App& app, CommandContext& ctx);           // hocc run --config EXPERIMENT
void register_render(CLI::App& app, CommandContext& ctx);        // hocc render --labels|--dataset ... --out DIR
void register_report(CLI::App& app, CommandContext& ctx);        // hocc report --results MANIFEST --out DIR
void register_train(CLI::App& app, CommandContext& ctx);         // hocc train --config C --data DATASET --out RUN_DIR
void register_predict(CLI::App& app, CommandContext& ctx);       // hocc predict --run RUN_DIR --data DATASET --out PRED
void register_model_info(CLI::App& app, CommandContext& ctx);    // hocc model-info --config C
void register_gate(CLI::App& app, CommandContext& ctx);          // hocc gate --result R --baseline B --config G
void register_compare(CLI::App& app, CommandContext& ctx);       // hocc compare A B [--out COMPARE.json]
void register_rig_coverage(CLI::App& app, CommandContext& ctx);  // hocc rig-coverage --rig R --out DIR
// Further commands register themselves in main.cpp (one line each):
//   register_simulate, register_annotate, register_eval, register_merge, register_render,
//   register_report, register_train, register_predict, register_model_info, register_run, ...

}  // namespace hocc::cli
