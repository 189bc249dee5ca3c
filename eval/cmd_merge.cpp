// hocc merge RESULT... --out MERGED.json: sums the per-clip counts of `hocc eval` results (for
// example the shards of --shard i/N) and recomputes every metric and the bootstrap CIs. The
// counts are integers, so the merge equals a single run over all frames exactly. Results with
// different metric configurations are refused.
#include <fstream>
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/error.h"
#include "eval/commands.h"
#include "metrics/evaluator.h"

namespace hocc::cli {

void register_merge(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("merge", "Merge `hocc eval` results (shards) exactly");
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("results", *inputs, "RESULT.json files")->required();
  cmd->add_option("--out", *out, "MERGED.json")->required();
  cmd->callback([inputs, out, &ctx]() {
    (void)ctx;
    std::vector<nlohmann::json> rs;
    for (const auto& p : *inputs) rs.push_back(parse_json(read_file(p), p));
    nlohmann::json merged;
    try {
      const metrics::Evaluator ev = metrics::Evaluator::merge_results(rs, *inputs);
      merged = ev.result();
    } catch (const nlohmann::json::exception& e) {
      throw InputError(std::string("merge: malformed result: ") + e.what());
    }
    merged["merged_from"] = *inputs;
    write_file_atomically(*out, merged.dump(1) + "\n");
    std::cout << metrics::format_table(merged);
    std::cout << "wrote " << *out << "\n";
  });
}

}  // namespace hocc::cli
