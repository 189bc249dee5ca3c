// hocc annotate: occupancy ground truth for a dataset (docs/ANNOTATION.md).
//
//   hocc annotate --data DATASET [--poses gt|odometry] [--align none|icp] [--align-scales 0.4,0.2,0.1]
//                 [--clips a,b] [--fidelity OUT.json] [--camera-stride N] [--threads N] [--fidelity-stride N]
//
// Writes DATASET/<clip>/<frame>/labels.npz for every frame of the chosen clips (each file
// atomically). Warnings (frames without points, dropped points) go to stderr; one summary line
// per clip to stdout. With --fidelity, the labels are compared with the true surfaces of the
// simulated scenes and OUT.json plus OUT.md (Markdown table) are written. With --poses odometry
// on a dataset that also has ground-truth poses, one line per clip gives the pose error of the
// odometry and, with --align icp, of the aligned poses (translation m, yaw deg).
#include <unistd.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "data/annotate/annotate.h"
#include "data/annotate/fidelity.h"
#include "data/dataset.h"
#include "eval/commands.h"

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {

struct AnnotateArgs {
  std::string data, poses = "gt", align = "none", clips, fidelity;
  int camera_stride = 1, threads = 0, fidelity_stride = 1;
  bool allow_provenance_mismatch = false;
  double cell_fraction = 0.5, box_margin_m = 0.05;
  std::vector<double> align_scales_m;  ///< empty: AlignOptions' default scales
};

void run_annotate(const AnnotateArgs& a) {
  const Dataset ds = Dataset::open(a.data);
  std::vector<std::string> clips = a.clips.empty() ? ds.meta().clips : split_comma_list(a.clips);
  if (clips.empty()) throw InputError("--clips: no clip named");
  size_t frames = 0;
  for (const auto& c : clips) frames += ds.clip(c).frames.size();  // InputError for an unknown clip
  annotate::FidelityOptions fo;
  fo.frame_stride = a.fidelity_stride;
  fo.threads = a.threads;
  // Before any label is written: a fidelity run that cannot finish must not rewrite the labels.
  if (!a.fidelity.empty()) annotate::check_fidelity_possible(ds, fo, a.allow_provenance_mismatch);

  annotate::AnnotateOptions opt;
  opt.poses = annotate::parse_pose_source(a.poses);
  opt.align = annotate::parse_alignment(a.align);
  opt.camera_stride = a.camera_stride;
  opt.threads = a.threads;
  opt.cell_fraction = a.cell_fraction;
  opt.box_margin_m = a.box_margin_m;
  if (!a.align_scales_m.empty()) {
    if (opt.align != annotate::Alignment::kIcp) throw InputError("--align-scales: only with --align icp");
    opt.align_options.voxel_sizes_m = a.align_scales_m;
  }

  annotate::check_annotate_options(opt);

  // Until every label is written the dataset mixes old and new labels: the marker makes reading
  // them an error if this run does not finish (killed, or a bad frame).
  const fs::path marker = ds.root() / Dataset::kAnnotatingMarker;
  const bool was_incomplete = fs::exists(marker);  // then only all clips make it whole again
  write_file_atomically(marker, "hocc annotate, pid " + std::to_string(::getpid()) + "\n");
  std::vector<annotate::ClipReport> reports;
  {
    Progress progress("annotate", 2 * frames, "frame passes");
    for (const auto& c : clips) {
      annotate::ClipReport r = annotate::annotate_clip(ds, c, opt, {}, &progress);
      for (const auto& w : r.warnings) std::cerr << "hocc: warning: " << w << "\n";
      reports.push_back(std::move(r));
    }
  }
  if (!was_incomplete || clips.size() == ds.meta().clips.size()) fs::remove(marker);
  for (const auto& r : reports)
    std::cout << r.clip << ": " << r.frames_written << " frames, " << r.points << " points (" << r.points_static
              << " static, " << r.points_dynamic << " dynamic, " << r.points_out_of_range << " out of range, "
              << r.points_stray << " of objects outside their boxes"
              << (r.points_body ? ", " + std::to_string(r.points_body) + " on the robot's body" : std::string())
              << "), " << r.static_cells << " static cells, " << r.objects << " objects, " << r.warnings.size()
              << " warnings, " << r.seconds_pass1 + r.seconds_pass2 << " s\n";
  auto print_error = [](const char* what, const annotate::PoseErrorStats& e) {
    std::cout << "  " << what << " pose error: translation median " << e.trans_median_m << " m, p95 " << e.trans_p95_m
              << " m, max " << e.trans_max_m << " m; yaw median " << e.yaw_median_deg << " deg, p95 " << e.yaw_p95_deg
              << " deg, max " << e.yaw_max_deg << " deg\n";
  };
  for (const auto& r : reports) {
    if (r.odometry_error || r.aligned_error) std::cout << r.clip << ":\n";
    if (r.odometry_error) print_error("odometry", *r.odometry_error);
    if (r.aligned_error) {
      print_error("aligned", *r.aligned_error);
      std::cout << "  alignment: " << r.alignment.failed.size() << " of " << r.frames << " frames kept odometry, "
                << r.alignment.seconds << " s\n";
    }
  }

  if (a.fidelity.empty()) return;
  const fs::path json_path(a.fidelity);
  fs::path md_path(json_path);
  md_path.replace_extension(".md");
  const annotate::FidelityStats all = annotate::write_fidelity_report(
      Dataset::open(a.data), clips, fo, a.align == "none" ? a.poses : a.poses + "+" + a.align, a.camera_stride,
      json_path);
  std::cout << "fidelity: mIoU " << all.miou(false) * 100 << " %, geometric IoU " << all.geometric_iou(false) * 100
            << " %, never observed " << (all.true_occupied ? 100.0 * all.never_observed / all.true_occupied : 0)
            << " % -> " << json_path.string() << ", " << md_path.string() << "\n";
}

}  // namespace

void register_annotate(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("annotate", "Occupancy ground truth (labels.npz) from LiDAR, boxes and poses");
  auto a = std::make_shared<AnnotateArgs>();
  cmd->add_option("--data", a->data, "Dataset folder")->required();
  cmd->add_option("--poses", a->poses, "Ego poses to accumulate with: gt | odometry")->capture_default_str();
  cmd->add_option("--align", a->align, "Motion alignment of the poses before accumulation: none | icp (Open3D ICP)")
      ->capture_default_str();
  cmd->add_option("--align-scales", a->align_scales_m,
                  "ICP voxel sizes in metres, coarse to fine, comma-separated (default 0.4,0.2,0.1)")
      ->delimiter(',');
  cmd->add_option("--clips", a->clips, "Comma-separated clip names (default: all)");
  cmd->add_option("--fidelity", a->fidelity,
                  "Compare with the simulator's true surfaces; writes this JSON and a .md table next to it");
  cmd->add_option("--fidelity-stride", a->fidelity_stride, "Fidelity on every n-th frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--allow-provenance-mismatch", a->allow_provenance_mismatch,
                "Measure fidelity even when the dataset was made by another simulator version (its scenes may differ)");
  cmd->add_option("--camera-stride", a->camera_stride, "One camera ray per NxN pixels for mask_camera")
      ->capture_default_str();
  cmd->add_option("--cell-fraction", a->cell_fraction, "Accumulation cell edge as a fraction of the voxel")
      ->capture_default_str();
  cmd->add_option("--box-margin", a->box_margin_m, "Boxes grown by this (m) when splitting points")
      ->capture_default_str();
  add_threads_option(cmd, a->threads, "Worker threads");
  cmd->callback([a, &ctx]() {
    run_annotate(*a);
    ctx.exit_code = 0;
  });
}

}  // namespace hocc::cli
