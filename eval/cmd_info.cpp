// hocc info DATASET: prints a summary of a dataset and validates every file of it.
#include "core/error.h"
#include "eval/commands.h"

namespace hocc::cli {

void register_info(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("info", "Summarise a dataset (clips, frames, classes, sizes) and validate all of it");
  auto dataset = std::make_shared<std::string>();
  cmd->add_option("dataset", *dataset, "Dataset folder")->required();
  cmd->callback([dataset, &ctx]() {
    (void)ctx;
    throw InputError(*dataset + ": dataset reading is not built yet");
  });
}

}  // namespace hocc::cli
