// hocc info DATASET: prints a summary of a dataset and validates every file of it.
#include <cstdio>
#include <iostream>
#include <map>

#include "core/progress.h"
#include "data/dataset.h"
#include "eval/commands.h"

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {
uintmax_t folder_bytes(const fs::path& p) {
  uintmax_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(p))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}
}  // namespace

void register_info(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("info", "Summarise a dataset (clips, frames, classes, sizes) and validate all of it");
  struct Opts {
    std::string dataset;
    bool quick = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("dataset", o->dataset, "Dataset folder")->required();
  cmd->add_flag("--metadata-only", o->quick, "Check only dataset.yaml, classes.yaml, rig.yaml and clip.json files");
  cmd->callback([o, &ctx]() {
    const Dataset d = Dataset::open(o->dataset);
    size_t frames = 0, labelled = 0;
    for (const auto& c : d.clips()) {
      frames += c.frames.size();
      for (const auto& f : c.frames) labelled += d.has_labels(c.name, f.id);
    }
    std::printf("dataset     %s (%s)\n", d.meta().name.c_str(), fs::absolute(d.root()).c_str());
    std::printf("scene type  %s, %.1f Hz\n", d.meta().scene_type.c_str(), d.meta().frame_rate_hz);
    std::printf("clips       %zu, frames %zu, with occupancy labels %zu\n", d.clips().size(), frames, labelled);
    for (const auto& [name, clips] : d.meta().splits) {
      size_t n = 0;
      for (const auto& c : clips) n += d.clip(c).frames.size();
      std::printf("  split %-6s %zu clips, %zu frames\n", name.c_str(), clips.size(), n);
    }
    std::printf("grid        %s\n", d.grid().describe().c_str());
    std::printf("classes     %s: %d ids, free %d, ignore %d, %zu evaluated\n", d.classes().name.c_str(),
                d.classes().num_ids(), d.classes().free_id, d.classes().ignore_id, d.classes().evaluated.size());
    std::printf("rig         %s: %zu cameras, LiDAR %zu beams x %d azimuths at %.0f Hz\n", d.rig().name.c_str(),
                d.rig().cameras.size(), d.rig().lidar.elevations_deg.size(), d.rig().lidar.num_azimuths(),
                d.rig().lidar.rate_hz);
    for (const auto& c : d.rig().cameras) {
      const auto fov = c.model.fov_deg();
      std::printf("  camera %-12s %s %d x %d, FOV %.1f x %.1f deg\n", c.name.c_str(),
                  CameraModel::type_name(c.model.type).c_str(), c.model.width, c.model.height, fov.x(), fov.y());
    }
    std::printf("size        %.1f MB\n", folder_bytes(d.root()) / 1e6);
    if (o->quick) {
      std::printf("metadata    valid\n");
      return;
    }
    // Full validation, clip by clip, with progress (on stderr: flush the summary first).
    std::fflush(stdout);
    Progress progress("validate", frames);
    std::map<int, size_t> label_points;
    for (const auto& c : d.clips()) {
      for (const auto& f : c.frames) {
        for (const auto& cam : d.rig().cameras) d.read_image(c.name, f.id, cam.name);
        const LidarSweep s = d.read_lidar(c.name, f.id);
        for (uint8_t l : s.label) ++label_points[l];
        d.read_boxes(c.name, f.id);
        if (d.has_labels(c.name, f.id)) d.read_labels(c.name, f.id);
        progress.advance();
      }
    }
    progress.finish();
    d.validate_all(false);  // cross-file checks (instances against boxes)
    std::printf("point labels");
    size_t total = 0;
    for (const auto& [l, n] : label_points) total += n;
    for (const auto& [l, n] : label_points)
      std::printf(" %s %.1f%%", l == kEgoBodyLabel ? "ego_body" : d.classes().name_of(l).c_str(),
                  total ? 100.0 * n / total : 0.0);
    std::printf("\nvalid       every file of every frame\n");
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
