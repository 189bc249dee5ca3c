// write_report: reads the manifest, then writes the sections in page order into a staging folder
// that is renamed into place once complete. The parts: report_manifest (input), report_results
// (reading metrics), report_table / report_page (HTML, Markdown, CSV, page assembly),
// report_tables, report_charts, report_dataset, report_gallery, report_provenance (the sections).
#include "render/report.h"

#include <optional>

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/report_manifest.h"
#include "render/report_index.h"
#include "render/report_page.h"
#include "render/report_sections.h"
#ifdef HOCC_RENDER_HAS_DATA
#include "data/dataset.h"
#endif

#ifndef HOCC_SOURCE_DIR
#define HOCC_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;

namespace hocc::render {

fs::path report_asset_dir() {
  if (const char* d = std::getenv("HOCC_RENDER_ASSETS")) return d;
  return fs::path(HOCC_SOURCE_DIR) / "render" / "assets";
}

ReportSummary write_report(const ReportOptions& opt) {
  using namespace report;
  if (fs::exists(opt.out) && !opt.force) throw InputError(opt.out.string() + ": exists (pass --force to replace it)");
  const Manifest m = read_manifest(opt.manifest);  // every result is read and checked before anything is written
  for (const char* f : {"vega.min.js", "vega-lite.min.js", "vega-embed.min.js", "three.min.js", "OrbitControls.js"})
    if (!fs::exists(report_asset_dir() / f))
      throw InputError(report_asset_dir().string() + ": bundled library " + f +
                       " missing (set HOCC_RENDER_ASSETS to the render/assets folder)");
  StagingDir staging(opt.out, "report");
  Page page;
  page.opt = opt;
  page.out = staging.path();
  fs::create_directories(page.out / "assets");
  fs::create_directories(page.out / "tables");
  fs::create_directories(page.out / "img");
  // The bundled libraries only: the page's own style and script are inlined (render/assets/page/).
  for (const auto& e : fs::directory_iterator(report_asset_dir()))
    if (e.is_regular_file()) fs::copy_file(e.path(), page.out / "assets" / e.path().filename());
  summary_section(m, page);
  benchmark_section(m, page);
  gate_section(m, page);
  charts_section(m, page);
  ablations_section(m, page);
#ifdef HOCC_RENDER_HAS_METRICS
  findings_section(m, page);
#endif
#ifdef HOCC_RENDER_HAS_DATA
  std::optional<Dataset> ds;
  dataset_section(m, page, ds);
  const Dataset* dataset = ds ? &*ds : nullptr;
  const std::string data_profile = ds ? ds->meta().name : "";
#else
  if (!m.dataset.empty()) throw InputError(opt.manifest.string() + ": dataset summaries need hocc_data in this build");
  const Dataset* dataset = nullptr;
  const std::string data_profile;
#endif
  fidelity_section(m, page);
  rig_coverage_section(m, page);
  gallery_section(m, page, dataset);
  bool commit_from_manifest = false;
  const std::string commit = report_commit(m, &commit_from_manifest);  // one git call for both uses
  provenance_section(m, page, commit, commit_from_manifest);
  for (const auto& t : page.tables) {
    write_file_atomically(page.out / "tables" / (t.id + ".md"), t.markdown());
    write_file_atomically(page.out / "tables" / (t.id + ".csv"), t.csv());
  }
  write_file_atomically(page.out / "index.html", page_html(m, page));
  write_file_atomically(page.out / "runs.json",
                        runs_json(m, data_profile, commit).dump(1) + "\n");  // hocc report --index
  staging.commit();
  return {m.runs.size(), page.tables.size(), page.charts.size(), page.images};
}

}  // namespace hocc::render
