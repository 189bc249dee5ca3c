// hocc: the command-line entry point. Parses the subcommand, runs it, and turns bad-input errors
// into one clear line on stderr and exit status 2.
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "core/error.h"
#include "core/names.h"
#include "core/runtime.h"
#include "eval/commands.h"

int main(int argc, char** argv) {
  hocc::init_runtime();
  CLI::App app{"hocc: 3D semantic occupancy for humanoid robots (simulate, annotate, train, evaluate, report)"};
  app.require_subcommand(1);
  // Bad options are one line too, like every other bad input ("Run with --help" would be a second).
  app.failure_message(
      [](const CLI::App*, const CLI::Error& e) { return std::string("hocc: error: ") + e.what() + " (see --help)\n"; });
  app.set_version_flag("--version", "hocc 0.1.0");
  hocc::cli::CommandContext ctx;
  app.add_flag("-v,--verbose", ctx.verbose, "More detail on stderr");

  hocc::cli::register_info(app, ctx);
  hocc::cli::register_simulate(app, ctx);
  hocc::cli::register_annotate(app, ctx);
  hocc::cli::register_eval(app, ctx);
  hocc::cli::register_merge(app, ctx);
  hocc::cli::register_run(app, ctx);
  hocc::cli::register_render(app, ctx);
  hocc::cli::register_report(app, ctx);
  hocc::cli::register_train(app, ctx);
  hocc::cli::register_predict(app, ctx);
  hocc::cli::register_model_info(app, ctx);
  hocc::cli::register_gate(app, ctx);
  hocc::cli::register_compare(app, ctx);
  hocc::cli::register_rig_coverage(app, ctx);

  // A mistyped command would otherwise be "A subcommand is required", which does not name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      const std::string near = hocc::closest_name(argv[1], names);
      std::cerr << "hocc: error: unknown command '" << argv[1] << "'"
                << (near.empty() ? "" : " (did you mean '" + near + "'?)") << "; commands: " << list << "\n";
      return hocc::kExitInputError;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : hocc::kExitInputError;
  } catch (const hocc::InputError& e) {
    std::cerr << "hocc: error: " << e.what() << "\n";
    return hocc::kExitInputError;
  } catch (const std::exception& e) {
    std::cerr << "hocc: internal error: " << e.what() << "\n";
    return 1;
  }
  return ctx.exit_code;
}
