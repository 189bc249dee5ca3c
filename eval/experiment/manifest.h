// The report manifest of an experiment (docs/REPORT.md): what `hocc report` reads to build the
// HTML report of a run of `hocc run`. Written just before the report stage runs, from the plan
// and what the stages before it left on disk (results, train.json, logs) and took (timings).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "eval/experiment/experiment.h"

namespace hocc::experiment {

/// The manifest of `plan`: its runs (the models whose result exists), ablations (those whose runs
/// all finished), dataset, fidelity, gate and provenance (git commit, machine, configs, seed).
/// `timings` maps stage names to {"seconds": s, ...} for the stages that ran or were cached.
/// Reads the model and data configs and the stage outputs; writes nothing.
nlohmann::json make_manifest(const Plan& plan, const nlohmann::json& timings);

/// The JSON document at `p`, or null when the file is absent or not valid JSON (a stage output
/// that does not exist yet, or a marker written by an older build).
nlohmann::json read_json_or_null(const std::filesystem::path& p);

/// Writes make_manifest(plan, timings) to plan.manifest (atomically).
void write_manifest(const Plan& plan, const nlohmann::json& timings);

}  // namespace hocc::experiment
