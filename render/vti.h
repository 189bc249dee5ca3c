// Export of voxel grids as VTK ImageData XML (.vti) for ParaView.
//
// Written by hand in VTK's documented XML format (ImageData, one CellData array per layer, raw
// appended data with UInt64 size headers): Debian's VTK 9.1 is built for X11 only and aborts
// without a display, and pulling ~1 GB of VTK in for one small writer is not worth it
// (../shared/spec/platform.md).
//
// The image's cells are the voxels: Origin = grid.min_m, Spacing = voxel_m, WholeExtent
// 0..X 0..Y 0..Z (points), so ParaView shows the grid in the ego frame, metres. VTK orders cells
// with x fastest; hocc stores z fastest (core/grid.h); the writer reorders.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/classset.h"
#include "core/grid.h"

namespace hocc::render {

/// One named per-voxel uint8 array (x-major, grid.num_voxels() values).
struct VtiLayer {
  std::string name;                    ///< e.g. "semantics", "mask_camera"
  const std::vector<uint8_t>* values;  ///< x-major (hocc order)
};

/// The .vti file's bytes. `classes` (optional) is written into an XML comment naming every id.
std::string vti_bytes(const GridSpec& grid, const std::vector<VtiLayer>& layers, const ClassSet* classes = nullptr);
/// Writes the file atomically. Throws InputError when a layer has the wrong size or no layers are given.
void write_vti(const std::filesystem::path& path, const GridSpec& grid, const std::vector<VtiLayer>& layers,
               const ClassSet* classes = nullptr);

}  // namespace hocc::render
