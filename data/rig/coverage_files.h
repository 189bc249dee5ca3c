// The names of the images `hocc rig-coverage` writes into each rig's folder
// (write_coverage_images, data/rig/coverage_output.h), for the report, which copies them by
// name. Header only, so that the report needs no link to the coverage code.
#pragma once

#include <string>

namespace hocc::rig {

/// The blind-spot map around the feet in body pose `pose`.
inline std::string floor_map_file(const std::string& pose) { return pose + "_floor.png"; }
/// The share of each grid column's voxels the cameras see, in body pose `pose`.
inline std::string top_view_file(const std::string& pose) { return pose + "_topview.png"; }
/// Each camera's floor footprint, without the body.
inline constexpr const char* kFootprintsFile = "footprints.png";

}  // namespace hocc::rig
