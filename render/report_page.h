// The page being written: its HTML body, tables and charts in page order, and the images written
// beside it, plus the text helpers every section uses. page_html assembles index.html around the
// body (style and script embedded from render/assets/page/). Internal to render/report*.cpp.
#pragma once

#include <cstddef>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "render/report.h"
#include "render/report_manifest.h"

namespace hocc::render::report {

/// `s` with & < > " escaped for HTML text and attribute values.
std::string html_escape(const std::string& s);
/// `v` with `decimals` decimals ("%.*f"), "-" when not finite.
std::string fmt(double v, int decimals);

/// A text cell ("-" when empty), a percentage cell of a fraction and a number cell.
TableCell text_cell(const std::string& s);
TableCell pct_cell(double fraction);
TableCell num_cell(double v, int decimals);

/// A Vega-Lite chart: drawn into <div id="chart-<id>"> from its spec inlined in the page.
struct Chart {
  std::string id, title, caption;
  nlohmann::json spec;
};

struct Page {
  std::filesystem::path out;  ///< the (staging) report folder
  ReportOptions opt;
  std::vector<Table> tables;  ///< every table, also written as tables/<id>.md and .csv
  std::vector<Chart> charts;
  std::ostringstream body;  ///< the sections' HTML, in page order
  size_t images = 0;        ///< PNG and WebP files written under img/
  bool viewer = false;      ///< a gallery frame has a 3D viewer (report_viewer.h): the page loads its script

  /// Marks the best cells, keeps the table and writes its HTML into the body.
  void add_table(Table t);
  /// Keeps the chart and writes its placeholder (and caption) into the body.
  void add_chart(const Chart& c);
  /// Writes img/<name> as PNG (BGR image) and counts it.
  void write_img(const std::string& name, const cv::Mat& img);
};

/// A linked image with its caption; `src` relative to index.html.
std::string figure(const std::string& src, const std::string& caption);

/// index.html: head (title, embedded style, the bundled chart libraries), navigation over the
/// sections the manifest has, the body, the chart specs and the script that draws them.
std::string page_html(const Manifest& m, const Page& page);

}  // namespace hocc::render::report
