// The leaderboard across experiments, `hocc report --index DIR` (docs/REPORT.md, "Leaderboard").
// Every report writes runs.json beside its index.html: the headline figures of its main runs
// (format hocc-report-runs/1). write_report_index finds those under a folder and writes one page
// with a row per run, sortable by any column, filtered by data profile, linking each report.
#pragma once

#include <cstddef>
#include <filesystem>

#include <nlohmann/json.hpp>

namespace hocc::render {

struct IndexSummary {
  size_t reports = 0;          ///< reports listed (folders with index.html and runs.json)
  size_t runs = 0;             ///< rows
  size_t without_runs = 0;     ///< report folders (index.html) without runs.json: written by an older hocc
  std::filesystem::path page;  ///< DIR/leaderboard.html
};

/// Reads every <report>/runs.json under `dir` (up to 4 folders deep, in path order) and writes
/// DIR/leaderboard.html, .md and .csv, each atomically. Throws InputError naming the file and the
/// field of a malformed runs.json, or when `dir` holds no report at all; nothing is written then.
IndexSummary write_report_index(const std::filesystem::path& dir);

namespace report {
struct Manifest;
/// runs.json of a report: title, experiment (provenance.profile), data profile (`data`: the
/// dataset's name, or ""), `commit` (report_commit), and per run (of the main table or only of an ablation: `main`):
/// name, method, modality, frames, params_m, mIoU, RayIoU, geometric_IoU (fractions, null when
/// absent), mIoU_ci95, predict_s_per_frame (the predict stage's wall time over the evaluated
/// frames), seeds and reference.
nlohmann::json runs_json(const Manifest& m, const std::string& data_profile, const std::string& commit);
}  // namespace report

}  // namespace hocc::render
