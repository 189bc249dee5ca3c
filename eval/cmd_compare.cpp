// hocc compare A B [--out COMPARE.json]: B against A on the same validation clips (docs/METRICS.md,
// "Comparing two results"). A and B are each an `hocc eval` result or a comma-separated list of
// them, one per training seed. Prints, for mIoU, RayIoU and geometric IoU, each side's mean and
// standard deviation over seeds, B - A with its 95 % paired bootstrap interval over clips, the
// probability of improvement and whether the interval excludes 0. Exit 2 for results that are
// not comparable (other metric configuration, other clips).
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/commands.h"
#include "metrics/compare.h"
#include "metrics/evaluator.h"

namespace hocc::cli {

namespace {

metrics::CompareSide read_side(const std::string& arg, const std::string& name) {
  metrics::CompareSide side;
  side.name = name.empty() ? arg : name;
  side.where = split_comma_list(arg);
  if (side.where.empty()) throw InputError("compare: '" + arg + "': no result file named");
  for (const auto& p : side.where) side.results.push_back(metrics::read_result_file(p));
  return side;
}

}  // namespace

void register_compare(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand(
      "compare", "B against A on the same clips: differences with paired bootstrap CIs and P(B > A) (seeds pooled)");
  struct Opts {
    std::string a, b, out, name_a, name_b;
    int resamples = metrics::CompareOptions{}.resamples;
    uint64_t seed = 0;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("A", o->a, "reference: RESULT.json, or R_seed0.json,R_seed1.json,... (one per seed)")->required();
  cmd->add_option("B", o->b, "compared: the same form as A")->required();
  cmd->add_option("--out", o->out, "Write the comparison as JSON (hocc-compare/1)");
  cmd->add_option("--name-a", o->name_a, "Name of A in the table (default: the argument)");
  cmd->add_option("--name-b", o->name_b, "Name of B in the table (default: the argument)");
  cmd->add_option("--resamples", o->resamples, "Bootstrap resamples of the clips")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the resampling")->capture_default_str();
  cmd->callback([o, &ctx]() {
    const metrics::CompareSide a = read_side(o->a, o->name_a), b = read_side(o->b, o->name_b);
    metrics::CompareOptions opt;
    opt.resamples = o->resamples;
    opt.seed = o->seed;
    const metrics::Comparison c = metrics::compare_results(a, b, opt);
    if (!o->out.empty()) write_file_atomically(o->out, c.to_json().dump(1) + "\n");
    std::cout << c.table();
    if (!o->out.empty()) std::cout << "wrote " << o->out << "\n";
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
