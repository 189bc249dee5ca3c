// The report's 3D viewer (docs/REPORT.md, "3D viewer"): each gallery frame's ground truth,
// prediction and error views as voxels to rotate, zoom and filter by class in the browser, offline.
// The frame's layers are written beside the page as a script, img/<stem>_voxels.js (loaded when
// the reader opens the viewer: a page opened from file:// may load scripts but not fetch JSON);
// render/assets/page/viewer.js draws them with the bundled three.js. Internal to render/report*.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/classset.h"
#include "core/grid.h"
#include "core/occupancy.h"
#include "render/report_page.h"

namespace hocc::render::report {

/// `v` run-length coded as (value, count 1..255) byte pairs in order, then base64 (RFC 4648, with
/// padding): the layers' encoding, decoded by viewer.js.
std::string rle_base64(const std::vector<uint8_t>& v);

/// Writes img/<stem>_voxels.js for one frame on `grid` (ego frame, metres): the layers "ground
/// truth" and, with `pred`, "prediction", "errors, observed voxels" (over the union of gt's masks,
/// every voxel without masks) and "errors, inside the camera mask" (when gt has one), each with
/// the palette of the ids it draws and their voxel count (the counts of the comparison panel).
/// Returns the viewer's placeholder HTML for the page body and marks the page as having a viewer.
std::string viewer_frame(Page& page, const std::string& stem, const GridSpec& grid, const ClassSet& classes,
                         const OccupancyFrame& gt, const OccupancyFrame* pred);

}  // namespace hocc::render::report
