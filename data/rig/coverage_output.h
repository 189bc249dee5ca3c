// What `hocc rig-coverage` writes of a RigCoverage (data/rig/coverage.h): its figures as JSON
// and its maps as PNG images (docs/RIG.md shows them).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/rig/coverage.h"

namespace hocc::rig {

/// Every figure of `rc` (shares as fractions, distances in metres, NaN as null), without the maps.
nlohmann::json coverage_json(const RigCoverage& rc, const CoverageOptions& options);

/// Writes into `dir` (which must exist), for each pose P: P_floor.png, the blind-spot map around
/// the feet (floor cells seen by cameras and LiDAR, cameras only, LiDAR only, neither, lost to the
/// body; the body's footprint; circles at the floor radii) and P_topview.png, the share of each grid
/// column's voxels the cameras see; and footprints.png, each camera's floor footprint (pose
/// "none"); the names are those of data/rig/coverage_files.h. Returns the file names written, in
/// that order. Deterministic.
std::vector<std::string> write_coverage_images(const RigCoverage& rc, const CoverageOptions& options,
                                               const std::filesystem::path& dir);

}  // namespace hocc::rig
