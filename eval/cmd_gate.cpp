// hocc gate --result RESULT.json --baseline BASELINE.json --config GATE.yaml [--out GATE.json]:
// the regression gate of a CI job (docs/GATES.md). Prints one row per check; exit status 0 when
// every check passes, 1 when one regressed, 2 for bad input (missing files, invalid JSON or YAML,
// results that are not comparable). GATE.json is written atomically in both outcomes.
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/commands.h"
#include "eval/gate/gate.h"
#include "metrics/evaluator.h"

namespace fs = std::filesystem;

namespace hocc::cli {

void register_gate(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("gate",
                                 "Compare an `hocc eval` result with a baseline result (regression gate: "
                                 "exit 1 when a check fails)");
  struct Opts {
    std::string result, baseline, config, out;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--result", o->result, "RESULT.json of the change under test")->required();
  cmd->add_option("--baseline", o->baseline, "BASELINE.json (for example results/baselines/quick.json)")->required();
  cmd->add_option("--config", o->config, "Gate YAML (configs/gates/*.yaml)")->required();
  cmd->add_option("--out", o->out, "Write the outcome as JSON (hocc-gate/1)");
  cmd->callback([o, &ctx]() {
    const gate::GateConfig cfg = gate::load_gate_config(o->config);
    const nlohmann::json baseline = metrics::read_result_file(o->baseline, "baseline");
    const nlohmann::json result = metrics::read_result_file(o->result, "result");
    const gate::GateOutcome g = gate::run_gate(cfg, baseline, o->baseline, result, o->result);
    if (!o->out.empty()) write_file_atomically(o->out, g.to_json().dump(1) + "\n");
    std::cout << g.format_table();
    if (!o->out.empty()) std::cout << "wrote " << o->out << "\n";
    ctx.exit_code = g.pass ? 0 : 1;
  });
}

}  // namespace hocc::cli
