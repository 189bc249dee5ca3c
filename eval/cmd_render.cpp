// hocc render: PNG views of occupancy grids, from a dataset's frames and clips or from bare
// labels.npz files; GT | prediction | error panels; turntable and clip animations (WebP); .vti export.
//
//   hocc render --labels A.npz [--pred B.npz] [--classes home] --out DIR
//   hocc render --dataset DS [--clip C ...] [--frame F ...] [--pred-root P] [--animate] --out DIR
//
// The output folder is filled under a temporary name and renamed into place at the end, so a failed
// run leaves nothing behind; an existing DIR is an error unless --force.
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/classset.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "core/progress.h"
#include "eval/commands.h"
#include "render/animation.h"
#include "render/panels.h"
#include "render/voxel_renderer.h"
#include "render/vti.h"
#ifdef HOCC_RENDER_HAS_DATA
#include "data/dataset.h"
#include "render/dataset_views.h"
#endif

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {

struct RenderArgs {
  std::vector<std::string> labels;
  std::string pred, dataset, pred_root, classes, grid = "auto", out, lidar_color = "class";
  std::vector<std::string> clips, frames, views{"chase"};
  std::vector<double> range;
  double voxel = 0;
  int width = 1280, height = 720, msaa = 4, turntable = 0, every = 1, frame_ms = 100;
  bool no_edges = false, no_lighting = false, vti = false, animate = false, force = false, no_images = false,
       no_lidar = false;
};

ClassSet load_classes(const std::string& spec) {
  if (spec.find('/') != std::string::npos || spec.find(".yaml") != std::string::npos) return ClassSet::load(spec);
  return ClassSet::builtin(spec);
}

GridSpec grid_for(const RenderArgs& a, const Eigen::Vector3i& dims, const std::string& file) {
  GridSpec g;
  if (!a.range.empty()) {
    if (a.range.size() != 6 || a.voxel <= 0)
      throw InputError("--range needs 6 numbers (xmin ymin zmin xmax ymax zmax, metres) and --voxel > 0");
    g = GridSpec::from_range({a.range[0], a.range[1], a.range[2]}, {a.range[3], a.range[4], a.range[5]}, a.voxel,
                             "--range/--voxel");
  } else if (a.grid == "humanoid" || (a.grid == "auto" && dims == GridSpec::humanoid().dims)) {
    g = GridSpec::humanoid();
  } else if (a.grid == "occ3d" || (a.grid == "auto" && dims == GridSpec::occ3d().dims)) {
    g = GridSpec::occ3d();
  } else {
    throw InputError(file + ": semantics of shape (" + std::to_string(dims.x()) + ", " + std::to_string(dims.y()) +
                     ", " + std::to_string(dims.z()) + ") match no known grid: pass --grid humanoid|occ3d or " +
                     "--range and --voxel");
  }
  if (g.dims != dims)
    throw InputError(file + ": semantics of shape (" + std::to_string(dims.x()) + ", " + std::to_string(dims.y()) +
                     ", " + std::to_string(dims.z()) + ") do not fit the grid " + g.describe());
  return g;
}

render::RenderOptions render_options(const RenderArgs& a) {
  render::RenderOptions o;
  o.width = a.width;
  o.height = a.height;
  o.msaa_samples = a.msaa;
  o.edges = !a.no_edges;
  o.lighting = !a.no_lighting;
  return o;
}

std::string view_stem(const std::string& v) {
  std::string s = v;
  for (char& c : s)
    if (c == ':' || c == '.') c = '_';
  return s;
}

void render_label_files(const RenderArgs& a, const fs::path& out) {
  render::Renderer renderer;
  const render::RenderOptions ro = render_options(a);
  if (!a.pred.empty() && a.labels.size() != 1) throw InputError("--pred compares with exactly one --labels file");
  for (const std::string& file : a.labels) {
    OccupancyFrame gt = read_occupancy(file, std::nullopt, false);
    const GridSpec grid = grid_for(a, gt.dims, file);
    const ClassSet cs = load_classes(a.classes.empty() ? (grid == GridSpec::occ3d() ? "occ3d" : "home") : a.classes);
    const render::VoxelPalette pal = render::VoxelPalette::from_classes(cs);
    const std::string stem = fs::path(file).stem().string();
    std::optional<OccupancyFrame> pred;
    if (!a.pred.empty()) pred = read_occupancy(a.pred, gt.dims, false);
    std::string errors;  // the counts do not depend on the view: one summary per file
    for (const std::string& v : a.views) {
      const render::ViewCamera cam = render::view_by_name(v, grid, double(ro.width) / ro.height);
      write_png(out / (stem + "_" + view_stem(v) + ".png"),
                render::render_grid(renderer, grid, gt.semantics, pal, cam, ro));
      if (pred) {
        const auto panel = render::comparison_panel(renderer, grid, cs, gt.semantics, pred->semantics, cam, ro,
                                                    gt.mask_camera.empty() ? nullptr : &gt.mask_camera,
                                                    gt.mask_lidar.empty() ? nullptr : &gt.mask_lidar);
        write_png(out / (stem + "_comparison_" + view_stem(v) + ".png"), panel.image);
        errors = panel.summary();
      }
    }
    if (a.turntable > 0) {
      render::AnimationOptions ao;
      ao.frame_ms = a.frame_ms;
      render::write_animated_webp(out / (stem + "_turntable.webp"),
                                  render::turntable_frames(renderer, grid, gt.semantics, pal, ro, a.turntable), ao);
    }
    if (a.vti) {
      std::vector<render::VtiLayer> layers{{"semantics", &gt.semantics}};
      if (!gt.mask_camera.empty()) layers.push_back({"mask_camera", &gt.mask_camera});
      if (!gt.mask_lidar.empty()) layers.push_back({"mask_lidar", &gt.mask_lidar});
      render::write_vti(out / (stem + ".vti"), grid, layers, &cs);
    }
    std::cout << file << ": " << grid.describe() << ", class set " << cs.name << "\n";
    if (!errors.empty()) std::cout << a.pred << " against " << file << ": " << errors << "\n";
  }
}

#ifdef HOCC_RENDER_HAS_DATA
std::optional<OccupancyFrame> find_prediction(const RenderArgs& a, const Dataset& ds, const std::string& clip,
                                              const std::string& frame) {
  if (a.pred_root.empty()) return std::nullopt;
  for (const fs::path& p :
       {fs::path(a.pred_root) / clip / frame / "labels.npz", fs::path(a.pred_root) / clip / (frame + ".npz")})
    if (fs::exists(p)) return read_occupancy(p, ds.grid().dims, false);
  throw InputError(a.pred_root + ": no prediction for clip " + clip + ", frame " + frame + " (looked for " + clip +
                   "/" + frame + "/labels.npz and " + clip + "/" + frame + ".npz)");
}

void render_dataset(const RenderArgs& a, const fs::path& out) {
  const Dataset ds = Dataset::open(a.dataset);
  std::vector<std::string> clips = a.clips;
  if (clips.empty()) clips = ds.meta().clips;
  render::Renderer renderer;
  render::FrameViewOptions fo;
  fo.render = render_options(a);
  fo.lidar_coloring = render::parse_point_coloring(a.lidar_color);
  fo.images = !a.no_images;
  fo.lidar = !a.no_lidar;
  fo.tile_width = std::max(160, a.width / 3);
  size_t total = 0;
  std::vector<std::pair<std::string, std::vector<std::string>>> work;
  for (const auto& c : clips) {
    std::vector<std::string> frames;
    const auto& info = ds.clip(c);
    if (a.frames.empty()) {
      for (size_t n = 0; n < info.frames.size(); n += size_t(std::max(1, a.every))) frames.push_back(info.frames[n].id);
    } else {
      frames = a.frames;
    }
    total += frames.size();
    work.emplace_back(c, frames);
  }
  Progress progress("render", total);
  for (const auto& [clip, frames] : work) {
    std::vector<cv::Mat> seq;
    for (const auto& f : frames) {
      const auto pred = find_prediction(a, ds, clip, f);
      for (const std::string& v : a.views) {
        fo.view = v;
        auto views = render::frame_views(renderer, ds, clip, f, pred ? &*pred : nullptr, fo);
        for (const auto& img : views) {
          const bool per_view = img.name == "occupancy" || img.name == "comparison";
          if (!per_view && v != a.views.front()) continue;  // camera and LiDAR views do not depend on --view
          const std::string name = per_view && a.views.size() > 1 ? img.name + "_" + view_stem(v) : img.name;
          write_png(out / clip / f / (name + ".png"), img.image);
          if (a.animate && v == a.views.front() && img.name == (pred ? "comparison" : "occupancy"))
            seq.push_back(img.image);
        }
      }
      if (a.vti && ds.has_labels(clip, f)) {
        const OccupancyFrame gt = ds.read_labels(clip, f);
        std::vector<render::VtiLayer> layers{{"semantics", &gt.semantics}};
        if (!gt.mask_camera.empty()) layers.push_back({"mask_camera", &gt.mask_camera});
        if (!gt.mask_lidar.empty()) layers.push_back({"mask_lidar", &gt.mask_lidar});
        render::write_vti(out / clip / f / "labels.vti", ds.grid(), layers, &ds.classes());
      }
      progress.advance();
    }
    if (a.animate) {
      if (seq.empty()) throw InputError(a.dataset + ": clip " + clip + " has no labelled frames to animate");
      render::AnimationOptions ao;
      ao.frame_ms = a.frame_ms;
      render::write_animated_webp(out / clip / "sequence.webp", seq, ao);
    }
  }
  progress.finish();
}
#endif

}  // namespace

void register_render(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("render", "Render occupancy grids, camera mosaics and LiDAR views as PNG (headless)");
  auto a = std::make_shared<RenderArgs>();
  cmd->add_option("--labels", a->labels, "labels.npz / prediction .npz files to render (bare files)");
  cmd->add_option("--pred", a->pred, "Prediction .npz to compare with the one --labels file (GT | pred | error)");
  cmd->add_option("--classes", a->classes,
                  "Class set: a built-in name (home, occ3d, ...) or a YAML file "
                  "(default: the dataset's; for bare files home, or occ3d on its grid)");
  cmd->add_option("--grid", a->grid, "Grid of bare files: auto (by shape), humanoid or occ3d")
      ->check(CLI::IsMember({"auto", "humanoid", "occ3d"}));
  cmd->add_option("--range", a->range, "Grid range of bare files: xmin ymin zmin xmax ymax zmax (ego frame, m)")
      ->expected(6);
  cmd->add_option("--voxel", a->voxel, "Voxel size of bare files with --range, metres");
  cmd->add_option("--dataset", a->dataset, "hocc dataset folder");
  cmd->add_option("--clip", a->clips, "Clip(s) of the dataset (default: all)");
  cmd->add_option("--frame", a->frames, "Frame id(s) within the clip(s) (default: all)");
  cmd->add_option("--every", a->every, "Render every n-th frame when no --frame is given")->check(CLI::PositiveNumber);
  cmd->add_option("--pred-root", a->pred_root,
                  "Predictions to compare with the dataset: PRED/<clip>/<frame>/labels.npz or PRED/<clip>/<frame>.npz");
  cmd->add_option("--view", a->views, "Camera preset(s): chase, bev, orbit, orbit:<azimuth deg>");
  cmd->add_option("--width", a->width, "Image width, pixels")->check(CLI::Range(16, 8192));
  cmd->add_option("--height", a->height, "Image height, pixels")->check(CLI::Range(16, 8192));
  cmd->add_option("--msaa", a->msaa, "Multisample anti-aliasing samples (0 = off)")->check(CLI::Range(0, 16));
  cmd->add_flag("--no-edges", a->no_edges, "Do not outline voxel faces");
  cmd->add_flag("--no-lighting", a->no_lighting, "Flat palette colours (no per-face shading)");
  cmd->add_option("--lidar-color", a->lidar_color, "LiDAR colouring: class, height or intensity")
      ->check(CLI::IsMember({"class", "height", "intensity"}));
  cmd->add_flag("--no-images", a->no_images, "Skip camera mosaics, panoramas and LiDAR-in-image views");
  cmd->add_flag("--no-lidar", a->no_lidar, "Skip the LiDAR views");
  cmd->add_option("--turntable", a->turntable, "Bare files: also an animated WebP turntable of N frames")
      ->check(CLI::Range(0, 360));
  cmd->add_flag("--animate", a->animate, "Dataset: an animated WebP of each clip's frames (sequence.webp)");
  cmd->add_option("--frame-ms", a->frame_ms, "Animation frame time, milliseconds")->check(CLI::Range(10, 10000));
  cmd->add_flag("--vti", a->vti, "Also export each grid as a VTK ImageData .vti file (ParaView)");
  cmd->add_option("--out", a->out, "Output folder (must not exist unless --force)")->required();
  cmd->add_flag("--force", a->force, "Replace an existing output folder");
  cmd->callback([a, &ctx]() {
    if (a->labels.empty() == a->dataset.empty()) throw InputError("hocc render: give either --labels or --dataset");
    if (fs::exists(a->out) && !a->force) throw InputError(a->out + ": exists (pass --force to replace it)");
    StagingDir staging(a->out, "render");
    if (!a->labels.empty()) {
      render_label_files(*a, staging.path());
    } else {
#ifdef HOCC_RENDER_HAS_DATA
      render_dataset(*a, staging.path());
#else
      throw InputError("hocc render --dataset: this build has no dataset reader (hocc_data)");
#endif
    }
    staging.commit();
    std::cout << "wrote " << a->out << "\n";
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
