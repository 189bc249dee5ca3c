// The parts of the report that read the manifest's dataset (built only with hocc_data): the
// dataset section and the gallery frames named by clip / frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/occupancy.h"
#include "data/dataset.h"
#include "render/animation.h"
#include "render/dataset_views.h"
#include "render/report_charts.h"
#include "render/report_page.h"
#include "render/report_sections.h"
#include "render/report_viewer.h"
#include "render/voxel_renderer.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc::render::report {

void dataset_section(const Manifest& m, Page& page, std::optional<Dataset>& ds) {
  if (m.dataset.empty()) return;
  ds = Dataset::open(m.dataset);
  const auto clips = ds->split(m.split);
  Table t;
  t.id = "dataset";
  t.title = "Dataset";
  t.caption =
      ds->meta().name + " (" + ds->meta().scene_type + "), split " + m.split + ", grid " + ds->grid().describe();
  t.header = {"Split", "Clips", "Frames", "Labelled frames"};
  t.best = {0, 0, 0, 0};
  std::vector<std::string> splits;
  for (const auto& [name, cl] : ds->meta().splits) splits.push_back(name);
  if (std::find(splits.begin(), splits.end(), "all") == splits.end()) splits.push_back("all");
  for (const auto& sp : splits) {
    size_t frames = 0, labelled = 0;
    const auto cl = ds->split(sp);
    for (const auto& c : cl)
      for (const auto& f : ds->clip(c).frames) {
        ++frames;
        labelled += ds->has_labels(c, f.id);
      }
    t.rows.push_back(
        {text_cell(sp), num_cell(double(cl.size()), 0), num_cell(double(frames), 0), num_cell(double(labelled), 0)});
  }
  page.body << "<section id=\"dataset\"><h2>Dataset</h2>\n";
  page.add_table(t);
  // Class frequencies over (up to max_frames, evenly spaced) labelled frames of the split.
  std::vector<std::pair<std::string, std::string>> frames;
  for (const auto& c : clips)
    for (const auto& f : ds->clip(c).frames)
      if (ds->has_labels(c, f.id)) frames.emplace_back(c, f.id);
  if (!frames.empty()) {
    const size_t n = std::min<size_t>(frames.size(), size_t(std::max(1, m.dataset_max_frames)));
    const ClassSet& cs = ds->classes();
    std::vector<double> count(256, 0);
    for (size_t k = 0; k < n; ++k) {
      const auto& [c, f] = frames[k * frames.size() / n];
      for (uint8_t v : ds->read_labels(c, f).semantics) count[v] += 1;
    }
    double occupied = 0;
    for (const auto& ci : cs.classes)
      if (ci.id != cs.free_id) occupied += count[ci.id];
    Table ft;
    ft.id = "class_frequencies";
    ft.title = "Class frequencies";
    ft.caption = "share of occupied voxels over " + std::to_string(n) + " labelled frames of split " + m.split + ".";
    ft.header = {"Class", "Voxels", "Share of occupied (%)"};
    ft.best = {0, 0, 0};
    json data = json::array();
    for (const auto& ci : cs.classes) {
      if (ci.id == cs.free_id) continue;
      const double share = occupied > 0 ? count[ci.id] / occupied : kNaN;
      ft.rows.push_back({text_cell(ci.name), num_cell(count[ci.id], 0), pct_cell(share)});
      if (count[ci.id] > 0) {
        char col[8];
        std::snprintf(col, sizeof(col), "#%02x%02x%02x", ci.color[0], ci.color[1], ci.color[2]);
        data.push_back({{"class", ci.name}, {"share", std::round(share * 1e8) / 1e6}, {"color", col}});
      }
    }
    page.add_table(ft);
    if (!data.empty())
      page.add_chart({"class_freq", "", "Class frequencies (log scale), coloured by the class palette.",
                      class_frequency_spec(data)});
  }
  page.body << "</section>\n";
}

void dataset_gallery(const Manifest& m, Page& page, const Dataset& ds) {
  std::vector<GalleryItem> items;
  for (const auto& it : m.gallery)
    if (it.gt.empty()) items.push_back(it);
  if (items.empty() && m.gallery.empty()) {
    // Evenly spaced labelled frames of the split.
    std::vector<GalleryItem> all;
    for (const auto& c : ds.split(m.split))
      for (const auto& f : ds.clip(c).frames)
        if (ds.has_labels(c, f.id)) all.push_back({c + "/" + f.id, c, f.id, {}, {}});
    const size_t n = std::min<size_t>(all.size(), size_t(std::max(0, m.gallery_max)));
    for (size_t k = 0; k < n; ++k) items.push_back(all[k * all.size() / n]);
  }
  if (items.empty()) return;
  const Run* run = nullptr;
  for (const auto& r : m.runs)
    if (r.name == m.gallery_run) run = &r;
  if (run && run->predictions.empty())
    throw InputError(m.path.string() + ": gallery run '" + run->name + "' has no 'predictions' folder");
  Renderer renderer;
  FrameViewOptions fo;
  fo.render.width = page.opt.image_width;
  fo.render.height = page.opt.image_height;
  fo.view = m.gallery_view;
  fo.tile_width = std::max(160, page.opt.image_width / 2);
  std::map<std::string, std::vector<cv::Mat>> seq;
  for (const auto& it : items) {
    std::optional<OccupancyFrame> pred;
    if (run) {
      bool found = false;
      for (const fs::path& p :
           {run->predictions / it.clip / it.frame / "labels.npz", run->predictions / it.clip / (it.frame + ".npz")})
        if (!found && fs::exists(p)) pred = read_occupancy(p, ds.grid().dims, false), found = true;
      if (!found)
        throw InputError(run->where + ": predictions " + run->predictions.string() + ": no prediction for " + it.clip +
                         "/" + it.frame);
    }
    const auto views = frame_views(renderer, ds, it.clip, it.frame, pred ? &*pred : nullptr, fo);
    page.body << "<div class=\"frame\"><h3>" << html_escape(it.title) << (run ? " - " + html_escape(run->name) : "")
              << "</h3>\n";
    for (const auto& v : views) {
      const std::string file = it.clip + "_" + it.frame + "_" + v.name + ".png";
      page.write_img(file, v.image);
      page.body << figure("img/" + file, v.caption);
      if (v.name == (pred ? "comparison" : "occupancy")) {
        cv::Mat small;
        cv::resize(v.image, small, cv::Size(v.image.cols / 2, v.image.rows / 2), 0, 0, cv::INTER_AREA);
        seq[it.clip].push_back(small);
      }
    }
    if (ds.has_labels(it.clip, it.frame))
      page.body << viewer_frame(page, it.clip + "_" + it.frame, ds.grid(), ds.classes(),
                                ds.read_labels(it.clip, it.frame), pred ? &*pred : nullptr);
    page.body << "</div>\n";
  }
  if (m.gallery_animate)
    for (const auto& [clip, frames] : seq)
      if (frames.size() >= 2) {
        write_animated_webp(page.out / "img" / (clip + "_sequence.webp"), frames, AnimationOptions{});
        ++page.images;
        page.body << figure("img/" + clip + "_sequence.webp", "clip " + clip + ": the gallery frames as an animation");
      }
}

}  // namespace hocc::render::report
