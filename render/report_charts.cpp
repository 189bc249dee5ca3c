// The Vega-Lite specs (render/report_charts.h) and the charts section: metric against size,
// per-class IoU, confidence intervals, training loss and validation curves.
#include "render/report_charts.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/report_page.h"
#include "render/report_results.h"
#include "render/report_sections.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render::report {

json vl_base(const std::string& title) {
  return {{"$schema", "https://vega.github.io/schema/vega-lite/v5.json"},
          {"title", title},
          {"background", "white"},
          {"config", {{"font", "sans-serif"}, {"view", {{"stroke", "#ddd"}}}}}};
}

namespace {
// A panel per metric, mIoU first.
const json kMetricColumns = {
    {"column", {{"field", "metric"}, {"type", "nominal"}, {"title", nullptr}, {"sort", {"mIoU", "RayIoU"}}}}};
}  // namespace

json bands_spec(const json& rows) {
  json s = vl_base("Metric per distance band");
  s["data"] = {{"values", rows}};
  s["facet"] = kMetricColumns;
  s["spec"] = {
      {"width", 300},
      {"height", 220},
      {"layer",
       {{{"mark", {{"type", "line"}, {"point", true}}},
         {"encoding",
          {{"x", {{"field", "band"}, {"type", "ordinal"}, {"sort", {{"field", "order"}}}, {"title", "distance band"}}},
           {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}}},
           {"color", {{"field", "run"}, {"type", "nominal"}}}}}}}}};
  return s;
}

json params_spec(const json& rows) {
  json s = vl_base("mIoU and RayIoU against parameters");
  s["data"] = {{"values", rows}};
  s["facet"] = kMetricColumns;
  s["resolve"] = {{"scale", {{"y", "independent"}}}};
  s["spec"] = {{"width", 320},
               {"height", 240},
               {"layer",
                {{{"mark", {{"type", "point"}, {"filled", true}, {"size", 90}}},
                  {"encoding",
                   {{"x",
                     {{"field", "params_m"},
                      {"type", "quantitative"},
                      {"title", "parameters (M)"},
                      {"scale", {{"zero", false}}}}},
                    {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}, {"scale", {{"zero", false}}}}},
                    {"color", {{"field", "modality"}, {"type", "nominal"}}},
                    {"tooltip", {{{"field", "run"}}, {{"field", "value"}}}}}}},
                 {{"mark", {{"type", "text"}, {"dy", -10}, {"fontSize", 11}}},
                  {"encoding",
                   {{"x", {{"field", "params_m"}, {"type", "quantitative"}}},
                    {"y", {{"field", "value"}, {"type", "quantitative"}}},
                    {"text", {{"field", "method"}}}}}}}}};
  return s;
}

json per_class_spec(const json& rows, const std::vector<std::string>& classes, size_t runs) {
  json s = vl_base("Per-class IoU");
  s["data"] = {{"values", rows}};
  s["width"] = std::max<int>(360, int(classes.size() * runs * 12));
  s["height"] = 240;
  s["mark"] = "bar";
  json sort = json::array();
  for (const auto& c : classes) sort.push_back(c);
  s["encoding"] = {{"x", {{"field", "class"}, {"type", "nominal"}, {"sort", sort}, {"title", nullptr}}},
                   {"xOffset", {{"field", "run"}}},
                   {"y", {{"field", "IoU"}, {"type", "quantitative"}, {"title", "IoU (%)"}}},
                   {"color", {{"field", "run"}, {"type", "nominal"}}},
                   {"tooltip", {{{"field", "run"}}, {{"field", "class"}}, {{"field", "IoU"}}}}};
  return s;
}

json ci_spec(const json& rows) {
  json s = vl_base("mIoU and RayIoU with 95% confidence intervals");
  s["data"] = {{"values", rows}};
  s["facet"] = kMetricColumns;
  s["resolve"] = {{"scale", {{"y", "independent"}}}};
  s["spec"] = {{"width", 280},
               {"height", 220},
               {"layer",
                {{{"mark", "bar"},
                  {"encoding",
                   {{"x", {{"field", "run"}, {"type", "nominal"}, {"title", nullptr}}},
                    {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}}},
                    {"color", {{"field", "run"}, {"type", "nominal"}, {"legend", nullptr}}}}}},
                 {{"mark", {{"type", "errorbar"}, {"ticks", true}}},
                  {"encoding",
                   {{"x", {{"field", "run"}, {"type", "nominal"}}},
                    {"y", {{"field", "lo"}, {"type", "quantitative"}, {"title", "%"}}},
                    {"y2", {{"field", "hi"}}}}}}}}};
  return s;
}

json series_spec(const std::string& title, const json& rows, bool points) {
  json s = vl_base(title);
  s["data"] = {{"values", rows}};
  s["facet"] = {{"field", "series"}, {"type", "nominal"}, {"title", nullptr}};
  s["columns"] = 3;  // wrapped: one panel per series, three to a row
  s["resolve"] = {{"scale", {{"y", "independent"}}}};
  s["spec"] = {{"width", 260},
               {"height", 180},
               {"mark", {{"type", "line"}, {"point", points}}},
               {"encoding",
                {{"x", {{"field", "step"}, {"type", "quantitative"}}},
                 {"y", {{"field", "value"}, {"type", "quantitative"}, {"scale", {{"zero", false}}}}},
                 {"color", {{"field", "run"}, {"type", "nominal"}}}}}};
  return s;
}

json ablation_spec(const std::string& title, const std::string& variable, bool numeric, const json& rows) {
  json s = vl_base(title);
  s["data"] = {{"values", rows}};
  s["width"] = 360;
  s["height"] = 220;
  json x = {{"field", "x"}, {"title", variable}};
  if (numeric) x["type"] = "quantitative", x["scale"] = {{"zero", false}};
  else x["type"] = "ordinal", x["sort"] = {{"field", "order"}};
  s["mark"] = {{"type", "line"}, {"point", true}};
  s["encoding"] = {{"x", x},
                   {"y", {{"field", "value"}, {"type", "quantitative"}, {"title", "%"}, {"scale", {{"zero", false}}}}},
                   {"color", {{"field", "metric"}, {"type", "nominal"}}},
                   {"tooltip", {{{"field", "run"}}, {{"field", "value"}}}}};
  return s;
}

json class_frequency_spec(const json& rows) {
  // On a log scale a bar from 0 has no length (log 0): bars rise from the power of ten below the
  // smallest share instead, which is also where the axis starts.
  double smallest = 100;
  for (const auto& r : rows) smallest = std::min(smallest, r.value("share", 100.0));
  const double base = std::pow(10.0, std::floor(std::log10(std::max(smallest, 1e-6))));
  json s = vl_base("Class frequencies");
  s["data"] = {{"values", rows}};
  s["width"] = 420;
  s["height"] = 220;
  s["mark"] = "bar";
  s["encoding"] = {{"x", {{"field", "class"}, {"type", "nominal"}, {"sort", "-y"}, {"title", nullptr}}},
                   {"y",
                    {{"field", "share"},
                     {"type", "quantitative"},
                     {"scale", {{"type", "log"}, {"domainMin", base}}},
                     {"title", "share of occupied voxels (%)"}}},
                   {"y2", {{"datum", base}}},
                   {"color", {{"field", "color"}, {"type", "nominal"}, {"scale", nullptr}, {"legend", nullptr}}}};
  return s;
}

namespace {

// A per-step CSV log of each run that has one (`log`: loss_log or val_log; header "step,<name>,...")
// as one panel per column; columns in `skip` are not plotted, blank / nan values are gaps.
void csv_chart(const Manifest& m, Page& page, fs::path Run::*log, const char* key, const std::set<std::string>& skip,
               const char* id, const char* title, const char* caption, bool points = false) {
  json rows = json::array();
  for (const auto& r : m.runs) {
    const fs::path& path = r.*log;
    if (path.empty()) continue;
    std::istringstream in(read_file(path));
    std::string line;
    std::vector<std::string> hdr;
    size_t ln = 0;
    while (std::getline(in, line)) {
      ++ln;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      std::vector<std::string> f;
      std::stringstream ss(line);
      std::string x;
      while (std::getline(ss, x, ',')) f.push_back(x);
      if (hdr.empty()) {
        hdr = f;
        if (hdr.size() < 2)
          throw InputError(r.where + ": " + key + " " + path.string() + ": expected a CSV header 'step,<loss>,...'");
        continue;
      }
      if (f.size() != hdr.size())
        throw InputError(r.where + ": " + key + " " + path.string() + ":" + std::to_string(ln) + ": " +
                         std::to_string(f.size()) + " fields, the header has " + std::to_string(hdr.size()));
      double step;
      try {
        step = std::stod(f[0]);
      } catch (...) {
        throw InputError(r.where + ": " + key + " " + path.string() + ":" + std::to_string(ln) + ": '" + f[0] +
                         "' is not a number");
      }
      for (size_t c = 1; c < f.size(); ++c) {
        char* end = nullptr;
        const double v = std::strtod(f[c].c_str(), &end);
        if (end == f[c].c_str() || !std::isfinite(v) || skip.count(hdr[c])) continue;  // blank / nan: gaps
        rows.push_back({{"run", r.name}, {"series", hdr[c]}, {"step", step}, {"value", v}});
      }
    }
  }
  if (rows.empty()) return;
  page.add_chart({id, "", caption, series_spec(title, rows, points)});
}

// A fraction as a chart value: percent, 4 decimals.
double pct(double fraction) { return std::round(fraction * 1e6) / 1e4; }

}  // namespace

void charts_section(const Manifest& m, Page& page) {
  const auto runs = m.main_runs();
  page.body << "<section id=\"charts\"><h2>Charts</h2>\n";
  // The report's comparison figure: metric against model size.
  json pts = json::array();
  for (const Run* r : runs)
    if (std::isfinite(r->params_m))
      for (const char* k : {"mIoU", "RayIoU"}) {
        const double v = result_metric(*r, k);
        if (std::isfinite(v))
          pts.push_back({{"run", r->name},
                         {"method", r->method},
                         {"modality", r->modality.empty() ? "-" : r->modality},
                         {"params_m", r->params_m},
                         {"metric", k},
                         {"value", pct(v)}});
      }
  if (!pts.empty())
    page.add_chart(
        {"params", "", "The comparison figure: each method's mIoU and RayIoU (%) against its size.", params_spec(pts)});
  // Per-class IoU bars.
  const auto cls = class_columns(runs);
  json bars = json::array();
  for (const Run* r : runs)
    for (const auto& c : cls) {
      const double v = class_iou(*r, c);
      if (std::isfinite(v)) bars.push_back({{"run", r->name}, {"class", c}, {"IoU", pct(v)}});
    }
  if (!bars.empty())
    page.add_chart({"per_class", "", "Per-class IoU (%) of every run.", per_class_spec(bars, cls, runs.size())});
  // Confidence intervals as error bars.
  json ci = json::array();
  for (const Run* r : runs)
    for (const char* k : {"mIoU", "RayIoU"}) {
      const double v = result_metric(*r, k);
      if (!std::isfinite(v)) continue;
      const auto c = ci_of(*r, k);
      json row = {{"run", r->name}, {"metric", k}, {"value", pct(v)}};
      if (std::isfinite(c.first) && std::isfinite(c.second)) row["lo"] = pct(c.first), row["hi"] = pct(c.second);
      ci.push_back(row);
    }
  if (!ci.empty())
    page.add_chart({"ci", "",
                    "Bars: the metric; whiskers: bootstrap 95% CI over clips (absent when the result has none).",
                    ci_spec(ci)});
  // Loss terms only: the epoch, the learning rate and the clock are not losses.
  csv_chart(m, page, &Run::loss_log, "loss_log", {"epoch", "lr", "seconds"}, "losses", "Training losses",
            "Loss logs of the runs that provide one (total and each term, per step).");
  csv_chart(m, page, &Run::val_log, "val_log", {"frames", "seconds"}, "val_curves",
            "Validation metrics during training",
            "The train.eval_every evaluations (docs/TRAINING.md): mIoU, geometric IoU and RayIoU (fractions) on the "
            "first frames of each validation clip, against the training step.",
            true);
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
