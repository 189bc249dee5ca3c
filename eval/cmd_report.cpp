// hocc report --results MANIFEST --out DIR: the self-contained HTML report of an experiment
// (benchmark and ablation tables, charts, dataset summary, fidelity, galleries, provenance).
// The manifest format is defined in docs/REPORT.md.
#include <iostream>
#include <memory>

#include "core/error.h"
#include "eval/commands.h"
#include "render/report.h"
#include "render/report_index.h"

namespace hocc::cli {

void register_report(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("report", "Write the HTML report of an experiment (opens from disk, no server)");
  auto opt = std::make_shared<render::ReportOptions>();
  auto manifest = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto index = std::make_shared<std::string>();
  auto* results = cmd->add_option("--results", *manifest,
                                  "Experiment manifest JSON listing the runs and their RESULT.json "
                                  "(docs/REPORT.md)");
  auto* out_opt = cmd->add_option("--out", *out, "Report folder to create (must not exist unless --force)");
  cmd->add_option("--index", *index,
                  "Instead of a report: DIR/leaderboard.html (and .md, .csv), a row per run of every report under "
                  "DIR")
      ->excludes(results)
      ->excludes(out_opt);
  cmd->add_flag("--force", opt->force, "Replace an existing report folder");
  cmd->add_option("--image-width", opt->image_width, "Width of each gallery view, pixels")->check(CLI::Range(64, 4096));
  cmd->add_option("--image-height", opt->image_height, "Height of each gallery view, pixels")
      ->check(CLI::Range(64, 4096));
  cmd->callback([opt, manifest, out, index, &ctx]() {
    if (!index->empty()) {
      const auto s = render::write_report_index(*index);
      std::cout << "wrote " << s.page.string() << ": " << s.runs << " runs of " << s.reports << " reports";
      if (s.without_runs)
        std::cout << " (" << s.without_runs << " reports without runs.json: written by an older hocc)";
      std::cout << "\n";
      ctx.exit_code = 0;
      return;
    }
    if (manifest->empty() || out->empty()) throw InputError("report: give --results and --out, or --index");
    opt->manifest = *manifest;
    opt->out = *out;
    const auto s = render::write_report(*opt);
    std::cout << "wrote " << *out << "/index.html: " << s.runs << " runs, " << s.tables << " tables, " << s.charts
              << " charts, " << s.images << " images\n";
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
