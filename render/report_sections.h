// The sections of the report page, in page order (docs/REPORT.md, "The page"). Each appends its
// HTML to page.body and its tables and charts to the page; it throws InputError (naming the
// manifest, run, file and field) for input it cannot use. Internal to render/report*.cpp.
#pragma once

#include <optional>

#include "render/report_manifest.h"
#include "render/report_page.h"

namespace hocc {
class Dataset;
}

namespace hocc::render::report {

/// The page's first section: headline metrics of each main run with intervals, the gate's verdict
/// and the findings' count, with links to the sections.
void summary_section(const Manifest& m, Page& page);
/// Main table (one row per main run), per-class precision / recall, distance bands (table, chart).
void benchmark_section(const Manifest& m, Page& page);
/// The regression gate's PASS / FAIL and every check; nothing when the manifest names no gate.
void gate_section(const Manifest& m, Page& page);
/// Metric against size, per-class IoU, confidence intervals, loss and validation curves.
void charts_section(const Manifest& m, Page& page);
/// One table and one curve per ablation.
void ablations_section(const Manifest& m, Page& page);
#ifdef HOCC_RENDER_HAS_DATA
/// Clips and frames per split and class frequencies; opens the manifest's dataset into `ds` (the
/// gallery draws its frames from it). Nothing when the manifest names no dataset.
void dataset_section(const Manifest& m, Page& page, std::optional<Dataset>& ds);
/// The gallery frames given by clip / frame (or, when the gallery lists none, `max_frames` evenly
/// spaced labelled frames of the split): every view of dataset_views.h, with the gallery run's
/// prediction when there is one, and each clip's frames as an animation.
void dataset_gallery(const Manifest& m, Page& page, const Dataset& ds);
#endif
#ifdef HOCC_RENDER_HAS_METRICS
/// The table of `others` (each but `ref`) against `ref`: differences with paired bootstrap
/// intervals over clips and the probability of improvement (metrics/compare.h); a row whose
/// results do not pair with the reference's says why. Nothing when no row is left or when the
/// reference's result has no per-clip counts.
void differences_table(Page& page, const Run& ref, const std::vector<const Run*>& others, const std::string& id,
                       const std::string& title);
/// One claim of the manifest on one metric, checked (render/report_differences.cpp).
struct FindingCheck {
  const Finding* finding = nullptr;
  std::string metric;
  std::string difference;       ///< "+1.23 [+0.40, +2.10]" (pp), or the bare difference without an interval
  double p_improvement = kNaN;  ///< P(better > worse) over the clips
  std::string verdict;          ///< holds | reversed | unresolved | not measured ...
};
/// Every (finding, metric) of the manifest, in order.
std::vector<FindingCheck> check_findings(const Manifest& m);
/// "Of N checks of the report's orderings: a hold, b reversed, c unresolved."
std::string findings_count(const std::vector<FindingCheck>& checks);
/// The manifest's findings: each claimed ordering with hocc's paired difference and whether it
/// holds, is reversed or is unresolved. Nothing when the manifest has none.
void findings_section(const Manifest& m, Page& page);
#endif
/// The annotation fidelity JSON as one table (all clips, then each), per-class IoU folded away.
void fidelity_section(const Manifest& m, Page& page);
/// A `hocc rig-coverage` output: its two tables and, per rig, each pose's floor map and the
/// camera footprints (copied under img/). Nothing when the manifest names none.
void rig_coverage_section(const Manifest& m, Page& page);
/// Rendered views of the gallery frames (PNG and animated WebP under img/); `ds` is the opened
/// dataset, nullptr when there is none (frames by clip / frame then are an error).
void gallery_section(const Manifest& m, Page& page, const Dataset* ds);
/// Commit, seed, machines, runs, stage timings and the configurations (copied to provenance/).
/// `commit` and where it came from: report_commit.
void provenance_section(const Manifest& m, Page& page, const std::string& commit, bool commit_from_manifest);
/// The commit the numbers come from: the manifest's provenance.git_commit, else the source tree's
/// HEAD (`from_manifest` says which); empty when neither is known.
std::string report_commit(const Manifest& m, bool* from_manifest = nullptr);

}  // namespace hocc::render::report
