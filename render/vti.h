// Export of voxel grids as VTK ImageData XML (.vti) for ParaView.
//
// Written with VTK's own vtkXMLImageDataWriter (raw appended data, UInt64 size headers, no
// compression): one uint8 CellData array per layer, the first one the active scalars. Only VTK's
// data model and XML IO are used, which need no display.
//
// The image's cells are the voxels: Origin = grid.min_m, Spacing = voxel_m (both ego frame,
// metres), WholeExtent 0..X 0..Y 0..Z (points), so ParaView shows the grid in the ego frame. VTK
// orders cells with x fastest; hocc stores z fastest (core/grid.h); the writer reorders.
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

/// The .vti file's bytes. `classes` (optional) is written into an XML comment before the VTKFile
/// element naming the class set, free and ignore ids and every class id. Throws InputError when a
/// layer has the wrong size or no layers are given.
std::string vti_bytes(const GridSpec& grid, const std::vector<VtiLayer>& layers, const ClassSet* classes = nullptr);
/// Writes vti_bytes to `path` atomically.
void write_vti(const std::filesystem::path& path, const GridSpec& grid, const std::vector<VtiLayer>& layers,
               const ClassSet* classes = nullptr);

}  // namespace hocc::render
