#include "render/report_viewer.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/panels.h"
#include "render/voxel_renderer.h"

namespace hocc::render::report {

using nlohmann::json;

std::string rle_base64(const std::vector<uint8_t>& v) {
  std::string bytes;
  for (size_t i = 0; i < v.size();) {
    size_t n = 1;
    while (i + n < v.size() && v[i + n] == v[i] && n < 255) ++n;
    bytes.push_back(char(v[i]));
    bytes.push_back(char(uint8_t(n)));
    i += n;
  }
  // Base64 by hand: a dozen lines, where a library for it would be a new dependency of hocc_render.
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t w = 0;
    for (size_t k = 0; k < 3; ++k) w = (w << 8) | (k < n ? uint8_t(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out.push_back(k <= n ? abc[(w >> (18 - 6 * k)) & 63] : '=');
  }
  return out;
}

namespace {

// One layer: its ids, the palette of the ids it draws ([id, name, [r, g, b]]) and how many voxels
// those ids cover.
json layer(const std::string& name, const std::vector<uint8_t>& ids, const std::vector<json>& palette) {
  std::vector<bool> drawn(256, false);
  for (const json& p : palette) drawn[p[0].get<int>()] = true;
  size_t count = 0;
  for (uint8_t v : ids) count += drawn[v];
  return {{"name", name}, {"ids", rle_base64(ids)}, {"palette", palette}, {"voxels", count}};
}

// The class set's drawn classes, and any other id in `ids` as "unknown id N" in the renderer's
// colour for unknown ids (magenta): bad labels are seen, as in the OSMesa views.
std::vector<json> class_palette(const ClassSet& cs, const std::vector<uint8_t>& ids) {
  const VoxelPalette pal = VoxelPalette::from_classes(cs);
  std::vector<json> out;
  std::vector<bool> known(256, false), present(256, false);
  for (const ClassInfo& c : cs.classes) {
    known[c.id] = true;
    if (pal.drawn[c.id]) {
      const Rgb& rgb = pal.color[c.id];
      out.push_back(json::array({c.id, c.name, {rgb[0], rgb[1], rgb[2]}}));
    }
  }
  for (uint8_t v : ids) present[v] = true;
  for (int id = 0; id < 256; ++id)
    if (present[id] && !known[id] && pal.drawn[id]) {
      const Rgb& rgb = pal.color[id];
      out.push_back(json::array({id, "unknown id " + std::to_string(id), {rgb[0], rgb[1], rgb[2]}}));
    }
  return out;
}

std::vector<json> error_palette_json() {
  const VoxelPalette ep = error_palette();
  std::vector<json> out;
  for (int k = 1; k < kNumErrorKinds; ++k) {
    const Rgb& rgb = ep.color[k];
    out.push_back(json::array({k, error_kind_name(ErrorKind(k)), {rgb[0], rgb[1], rgb[2]}}));
  }
  return out;
}

}  // namespace

std::string viewer_frame(Page& page, const std::string& stem, const GridSpec& grid, const ClassSet& cs,
                         const OccupancyFrame& gt, const OccupancyFrame* pred) {
  if (gt.semantics.size() != grid.num_voxels())
    throw InputError("3D viewer " + stem + ": ground truth has " + std::to_string(gt.semantics.size()) +
                     " voxels, the grid " + std::to_string(grid.num_voxels()));
  json layers = json::array({layer("ground truth", gt.semantics, class_palette(cs, gt.semantics))});
  if (pred) {
    layers.push_back(layer("prediction", pred->semantics, class_palette(cs, pred->semantics)));
    const std::vector<uint8_t> observed = observed_mask(gt.semantics.size(), &gt.mask_camera, &gt.mask_lidar);
    const std::vector<json> errors = error_palette_json();
    layers.push_back(layer(
        observed.empty() ? "errors, every voxel" : "errors, observed voxels",
        classify_errors(gt.semantics, pred->semantics, cs, observed.empty() ? nullptr : &observed, nullptr), errors));
    if (!gt.mask_camera.empty())
      layers.push_back(layer("errors, inside the camera mask",
                             classify_errors(gt.semantics, pred->semantics, cs, &gt.mask_camera, nullptr), errors));
  }
  const json frame = {{"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}},
                      {"min_m", {grid.min_m.x(), grid.min_m.y(), grid.min_m.z()}},
                      {"voxel_m", grid.voxel_m},
                      {"layers", layers}};
  write_file_atomically(page.out / "img" / (stem + "_voxels.js"),
                        "hoccViewer.add(" + json(stem).dump() + ", " + frame.dump() + ");\n");
  page.viewer = true;
  return "<div class=\"viewer\" id=\"viewer-" + html_escape(stem) + "\" data-src=\"img/" + html_escape(stem) +
         "_voxels.js\"><button type=\"button\">Open the 3D view (rotate, zoom, choose classes)</button></div>\n";
}

}  // namespace hocc::render::report
