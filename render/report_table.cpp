// Table (render/report.h) as HTML, Markdown and CSV, and the report's text helpers.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "render/report.h"
#include "render/report_page.h"

namespace hocc::render {

using report::html_escape;
using report::kNaN;

namespace {

std::string md_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '|') o += "\\|";
    else if (c == '\n') o += ' ';
    else o += c;
  }
  return o;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

}  // namespace

namespace report {

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", decimals, v);
  return b;
}

TableCell text_cell(const std::string& s) { return {s.empty() ? "-" : s, kNaN, false}; }
TableCell pct_cell(double f) { return {format_percent(f), std::isfinite(f) ? 100.0 * f : kNaN, false}; }
TableCell num_cell(double v, int dec) { return {fmt(v, dec), std::isfinite(v) ? v : kNaN, false}; }

}  // namespace report

std::string format_percent(double f) { return std::isfinite(f) ? report::fmt(100.0 * f, 2) : "-"; }

void Table::mark_best() {
  for (size_t c = 0; c < header.size() && c < best.size(); ++c) {
    if (best[c] == 0) continue;
    double b = kNaN;
    for (const auto& r : rows)
      if (c < r.size() && std::isfinite(r[c].value))
        b = std::isnan(b) ? r[c].value : (best[c] > 0 ? std::max(b, r[c].value) : std::min(b, r[c].value));
    if (std::isnan(b) || rows.size() < 2) continue;
    for (auto& r : rows)
      if (c < r.size()) r[c].best = std::isfinite(r[c].value) && r[c].value == b;
  }
}

std::string Table::markdown() const {
  std::ostringstream o;
  o << "**" << md_escape(title) << "**";
  if (!caption.empty()) o << " " << md_escape(caption);
  o << "\n\n|";
  for (const auto& h : header) o << " " << md_escape(h) << " |";
  o << "\n|";
  for (size_t c = 0; c < header.size(); ++c) o << (c == 0 ? " --- |" : " ---: |");
  o << "\n";
  for (const auto& r : rows) {
    o << "|";
    for (const auto& cell : r)
      o << " " << (cell.best ? "**" + md_escape(cell.text) + "**" : md_escape(cell.text)) << " |";
    o << "\n";
  }
  return o.str();
}

std::string Table::csv() const {
  std::ostringstream o;
  for (size_t c = 0; c < header.size(); ++c) o << (c ? "," : "") << csv_field(header[c]);
  o << "\r\n";
  for (const auto& r : rows) {
    for (size_t c = 0; c < r.size(); ++c) o << (c ? "," : "") << csv_field(r[c].text == "-" ? "" : r[c].text);
    o << "\r\n";
  }
  return o.str();
}

std::string Table::html() const {
  std::ostringstream o;
  o << "<figure class=\"table\"><figcaption><b>" << html_escape(title) << "</b>";
  if (!caption.empty()) o << " " << html_escape(caption);
  const std::string files = html_escape(files_dir + id);
  o << " <span class=\"files\">(<a href=\"" << files << ".md\">Markdown</a>, <a href=\"" << files
    << ".csv\">CSV</a>)</span></figcaption>\n<table id=\"table-" << html_escape(id) << "\"><thead><tr>";
  for (const auto& h : header) o << "<th>" << html_escape(h) << "</th>";
  o << "</tr></thead><tbody>\n";
  for (const auto& r : rows) {
    o << "<tr>";
    for (size_t c = 0; c < r.size(); ++c) {
      const bool num = std::isfinite(r[c].value);
      o << "<td"
        << (r[c].best ? " class=\"best num\""
            : num     ? " class=\"num\""
                      : "")
        << ">" << html_escape(r[c].text) << "</td>";
    }
    o << "</tr>\n";
  }
  o << "</tbody></table></figure>\n";
  return o.str();
}

}  // namespace hocc::render
