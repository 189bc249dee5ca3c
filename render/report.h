// The HTML report: a self-contained folder (index.html, images, tables as HTML + Markdown + CSV,
// the charting library) written from an experiment manifest (docs/REPORT.md) and the result JSON
// files of `hocc eval` (docs/METRICS.md) that it lists.
//
// The folder opens from disk with no server and no network: chart specs and their data are inlined
// in index.html, Vega / Vega-Lite / vega-embed are copied beside it (render/assets/). The whole
// folder is written under a temporary name and renamed into place only when complete, so missing
// or malformed input leaves nothing behind (hocc::StagingDir). Output is deterministic: nothing
// depends on the clock unless the manifest provides a date.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hocc::render {

/// One table cell: its text as shown and, for numbers, the value (NaN otherwise).
struct TableCell {
  std::string text;
  double value = std::numeric_limits<double>::quiet_NaN();
  bool best = false;
};

/// A table written as HTML (in the page), Markdown and CSV (files beside the page).
struct Table {
  std::string id;  ///< file stem and HTML id, e.g. "main"
  std::string title;
  std::string caption;  ///< one line below the title
  std::vector<std::string> header;
  /// Per column: +1 highlight the largest value, -1 the smallest, 0 none.
  std::vector<int> best;
  std::vector<std::vector<TableCell>> rows;
  std::string files_dir = "tables/";  ///< where the page links its Markdown and CSV (relative to the page)

  /// Sets TableCell::best on the best numeric cell(s) of each column with best != 0 (ties all marked).
  void mark_best();
  std::string markdown() const;  ///< GitHub pipe table, best values in bold
  std::string csv() const;       ///< RFC 4180; numbers as shown, missing values empty
  std::string html() const;      ///< <table id="table-<id>"> ... best cells class="best"
};

/// Formats a fraction as a percentage with 2 decimals ("35.45"); "-" for NaN / absent values.
std::string format_percent(double fraction);

struct ReportOptions {
  std::filesystem::path manifest;  ///< experiment manifest JSON (docs/REPORT.md)
  std::filesystem::path out;       ///< report folder to create
  bool force = false;              ///< replace `out` if it exists
  int image_width = 960;           ///< size of each rendered voxel / LiDAR view in galleries, pixels
  int image_height = 540;
};

struct ReportSummary {
  size_t runs = 0, tables = 0, charts = 0, images = 0;
};

/// Writes the report. Throws InputError naming the manifest, the run (index and name), the file and
/// the field when anything is missing or malformed; nothing is written then.
ReportSummary write_report(const ReportOptions& options);

/// The folder with the bundled browser libraries: $HOCC_RENDER_ASSETS if set, else
/// <source>/render/assets.
std::filesystem::path report_asset_dir();

}  // namespace hocc::render
