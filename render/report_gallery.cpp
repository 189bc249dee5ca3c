// The report's gallery: rendered views of bare ground-truth / prediction files here, of dataset
// frames in report_dataset.cpp.
#include <algorithm>
#include <optional>
#include <string>

#include "core/classset.h"
#include "core/error.h"
#include "core/grid.h"
#include "core/occupancy.h"
#include "render/animation.h"
#include "render/panels.h"
#include "render/report_page.h"
#include "render/report_sections.h"
#include "render/report_viewer.h"
#include "render/voxel_renderer.h"

namespace hocc::render::report {

namespace {

// The manifest's gallery frames given as files (gt, optional pred): the comparison panel or the
// ground truth, and a turntable when animated. The grid is the humanoid or the Occ3D one by shape.
void bare_gallery(const Manifest& m, Page& page) {
  const ClassSet cs = m.classes.find('/') != std::string::npos || m.classes.find(".yaml") != std::string::npos
                          ? ClassSet::load(m.resolve(m.classes))
                          : ClassSet::builtin(m.classes);
  Renderer renderer;
  RenderOptions ro;
  ro.width = page.opt.image_width;
  ro.height = page.opt.image_height;
  int n = 0;
  for (const auto& it : m.gallery) {
    if (it.gt.empty()) continue;
    const OccupancyFrame gt = read_occupancy(it.gt, std::nullopt, false);
    GridSpec g = GridSpec::humanoid();
    if (gt.dims == GridSpec::occ3d().dims) g = GridSpec::occ3d();
    if (gt.dims != g.dims)
      throw InputError(it.gt.string() + ": semantics shape matches neither the humanoid nor the occ3d grid");
    const ViewCamera cam = view_by_name(m.gallery_view, g, double(ro.width) / ro.height);
    const std::string stem = "gallery_" + std::to_string(n++);
    page.body << "<div class=\"frame\"><h3>" << html_escape(it.title) << "</h3>\n";
    if (!it.pred.empty()) {
      const OccupancyFrame pr = read_occupancy(it.pred, gt.dims, false);
      const auto p =
          comparison_panel(renderer, g, cs, gt.semantics, pr.semantics, cam, ro, &gt.mask_camera, &gt.mask_lidar);
      page.write_img(stem + "_comparison.png", p.image);
      page.body << figure("img/" + stem + "_comparison.png", "ground truth | prediction; " + p.summary());
      page.body << viewer_frame(page, stem, g, cs, gt, &pr);
    } else {
      page.write_img(stem + "_occupancy.png",
                     render_grid(renderer, g, gt.semantics, VoxelPalette::from_classes(cs), cam, ro));
      page.body << figure("img/" + stem + "_occupancy.png", "ground truth");
      page.body << viewer_frame(page, stem, g, cs, gt, nullptr);
    }
    if (m.gallery_animate) {
      RenderOptions small = ro;
      small.width = std::min(ro.width, 480);
      small.height = std::min(ro.height, 270);
      small.msaa_samples = 0;
      AnimationOptions ao;
      write_animated_webp(page.out / "img" / (stem + "_turntable.webp"),
                          turntable_frames(renderer, g, gt.semantics, VoxelPalette::from_classes(cs), small, 12), ao);
      ++page.images;
      page.body << figure("img/" + stem + "_turntable.webp", "turntable of the ground truth (animated WebP)");
    }
    page.body << "</div>\n";
  }
}

}  // namespace

void gallery_section(const Manifest& m, Page& page, [[maybe_unused]] const Dataset* ds) {
  if (!m.has_gallery && m.dataset.empty()) return;
  page.body << "<section id=\"gallery\"><h2>Gallery</h2>\n";
  bool dataset_items = false;
  for (const auto& it : m.gallery) dataset_items |= it.gt.empty();
  bare_gallery(m, page);
  if (dataset_items || (m.gallery.empty() && !m.dataset.empty())) {
#ifdef HOCC_RENDER_HAS_DATA
    if (!ds) throw InputError(m.path.string() + ": gallery frames by clip/frame need a 'dataset'");
    dataset_gallery(m, page, *ds);
#else
    throw InputError(m.path.string() + ": gallery frames from a dataset need hocc_data in this build");
#endif
  }
  page.body << "</section>\n";
}

}  // namespace hocc::render::report
