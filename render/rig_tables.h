// The tables of `hocc rig-coverage` (docs/RIG.md) built from its coverage.json, shared by the
// command's own page and the report's "Sensor coverage" section.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "render/report.h"

namespace hocc::render {

/// A row per rig and pose: grid and floor shares seen, nearest floor, what the body hides (in %
/// and metres). `coverage` is the whole coverage.json; `where` names it in errors (InputError
/// "<where>: rigs[i].poses[j]: <field>: missing").
Table rig_coverage_table(const nlohmann::json& coverage, const std::string& where);
/// A row per pair of neighbouring cameras of each rig.
Table rig_overlaps_table(const nlohmann::json& coverage, const std::string& where);

}  // namespace hocc::render
