#include "data/annotate/fidelity.h"

#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parallel.h"
#include "data/annotate/visibility.h"
#include "data/annotate/voxelize.h"

#if HOCC_ANNOTATE_WITH_SIM
#include "data/sim/simulator.h"
#endif

namespace hocc::annotate {

FidelityStats::FidelityStats(const ClassSet& classes) : classes_(classes) {
  for (int m = 0; m < 2; ++m) {
    tp[m].assign(classes.num_ids(), 0);
    fp[m].assign(classes.num_ids(), 0);
    fn[m].assign(classes.num_ids(), 0);
  }
}

void FidelityStats::add(const std::vector<uint8_t>& truth, const OccupancyFrame& a) {
  if (truth.size() != a.semantics.size() || a.mask_camera.size() != a.semantics.size())
    throw std::invalid_argument("FidelityStats::add: sizes differ or mask_camera missing");
  const int n = classes_.num_ids();
  const uint8_t free_id = classes_.free_id;
  for (size_t v = 0; v < truth.size(); ++v) {
    const uint8_t t = truth[v], p = a.semantics[v];
    const bool t_occ = t != free_id, p_occ = p != free_id;
    const int masks = a.mask_camera[v] ? 2 : 1;
    for (int m = 0; m < masks; ++m) {
      if (t_occ && p_occ) ++geo_tp[m];
      else if (p_occ) ++geo_fp[m];
      else if (t_occ) ++geo_fn[m];
      if (t == p) {
        if (t < n) ++tp[m][t];
      } else {
        if (p < n) ++fp[m][p];
        if (t < n) ++fn[m][t];
      }
    }
    if (t_occ) {
      ++true_occupied;
      never_observed += !p_occ;
      outside_camera += !a.mask_camera[v];
    }
  }
  ++frames;
}

const char* const FidelityStats::kVisNames[FidelityStats::kVis] = {"mask_camera", "mask_lidar",
                                                                   "mask_camera_procedure_on_true_voxels"};

void FidelityStats::add_visibility(const std::vector<uint8_t>& true_camera, const std::vector<uint8_t>& true_lidar,
                                   const std::vector<uint8_t>& camera_on_true_voxels, const OccupancyFrame& a) {
  const std::vector<uint8_t>* truth[kVis] = {&true_camera, &true_lidar, &true_camera};
  const std::vector<uint8_t>* mask[kVis] = {&a.mask_camera, &a.mask_lidar, &camera_on_true_voxels};
  for (int m = 0; m < kVis; ++m) {
    if (truth[m]->size() != a.semantics.size() || mask[m]->size() != a.semantics.size())
      throw std::invalid_argument("FidelityStats::add_visibility: sizes differ or a mask is missing");
    const uint8_t *t = truth[m]->data(), *k = mask[m]->data();
    for (size_t v = 0; v < a.semantics.size(); ++v) {
      const bool tv = t[v] != 0, kv = k[v] != 0;
      vis_both[m] += tv && kv;
      vis_mask_only[m] += kv && !tv;
      vis_truth_only[m] += tv && !kv;
      vis_truth_only_occupied[m] += tv && !kv && a.semantics[v] != classes_.free_id;
    }
  }
  ++vis_frames;
}

double FidelityStats::mask_recall(int m) const {
  const uint64_t d = vis_both[m] + vis_truth_only[m];
  return d == 0 ? std::nan("") : double(vis_both[m]) / double(d);
}

double FidelityStats::mask_precision(int m) const {
  const uint64_t d = vis_both[m] + vis_mask_only[m];
  return d == 0 ? std::nan("") : double(vis_both[m]) / double(d);
}

void FidelityStats::merge(const FidelityStats& o) {
  if (tp[0].empty()) {
    *this = o;
    return;
  }
  for (int m = 0; m < kVis; ++m) {
    vis_both[m] += o.vis_both[m];
    vis_mask_only[m] += o.vis_mask_only[m];
    vis_truth_only[m] += o.vis_truth_only[m];
    vis_truth_only_occupied[m] += o.vis_truth_only_occupied[m];
  }
  vis_frames += o.vis_frames;
  for (int m = 0; m < 2; ++m) {
    for (size_t c = 0; c < tp[m].size(); ++c) {
      tp[m][c] += o.tp[m][c];
      fp[m][c] += o.fp[m][c];
      fn[m][c] += o.fn[m][c];
    }
    geo_tp[m] += o.geo_tp[m];
    geo_fp[m] += o.geo_fp[m];
    geo_fn[m] += o.geo_fn[m];
  }
  true_occupied += o.true_occupied;
  never_observed += o.never_observed;
  outside_camera += o.outside_camera;
  frames += o.frames;
}

double FidelityStats::class_iou(int c, bool in_mask) const {
  const int m = in_mask ? 1 : 0;
  const uint64_t d = tp[m][c] + fp[m][c] + fn[m][c];
  return d == 0 ? std::nan("") : double(tp[m][c]) / double(d);
}

double FidelityStats::miou(bool in_mask) const {
  double s = 0;
  int k = 0;
  for (uint8_t c : classes_.evaluated) {
    const double x = class_iou(c, in_mask);
    if (std::isnan(x)) continue;
    s += x;
    ++k;
  }
  return k ? s / k : std::nan("");
}

double FidelityStats::geometric_iou(bool in_mask) const {
  const int m = in_mask ? 1 : 0;
  const uint64_t d = geo_tp[m] + geo_fp[m] + geo_fn[m];
  return d == 0 ? std::nan("") : double(geo_tp[m]) / double(d);
}

namespace {
nlohmann::json num_or_null(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }
std::string pct(double x) {
  if (std::isnan(x)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 100 * x);
  return b;
}
}  // namespace

nlohmann::json FidelityStats::to_json() const {
  nlohmann::json j;
  j["frames"] = frames;
  j["true_occupied_voxels"] = true_occupied;
  j["never_observed"] = num_or_null(true_occupied ? double(never_observed) / true_occupied : std::nan(""));
  j["outside_camera"] = num_or_null(true_occupied ? double(outside_camera) / true_occupied : std::nan(""));
  for (int m = 0; m < 2; ++m) {
    nlohmann::json s;
    s["miou"] = num_or_null(miou(m == 1));
    s["geometric_iou"] = num_or_null(geometric_iou(m == 1));
    nlohmann::json per = nlohmann::json::object();
    for (uint8_t c : classes_.evaluated) {
      nlohmann::json e;
      e["iou"] = num_or_null(class_iou(c, m == 1));
      e["tp"] = tp[m][c];
      e["fp"] = fp[m][c];
      e["fn"] = fn[m][c];
      per[classes_.name_of(c)] = e;
    }
    s["classes"] = per;
    j[m == 0 ? "all_voxels" : "mask_camera"] = s;
  }
  nlohmann::json vis;
  vis["frames"] = vis_frames;
  for (int m = 0; m < kVis; ++m) {
    nlohmann::json e;
    e["recall"] = num_or_null(mask_recall(m));
    e["precision"] = num_or_null(mask_precision(m));
    e["voxels_in_both"] = vis_both[m];
    e["voxels_mask_only"] = vis_mask_only[m];
    e["voxels_truth_only"] = vis_truth_only[m];
    e["voxels_truth_only_annotated_occupied"] = vis_truth_only_occupied[m];
    vis[kVisNames[m]] = e;
  }
  j["visibility"] = vis;
  return j;
}

std::string fidelity_markdown(const FidelityStats& s, const std::string& title) {
  std::ostringstream o;
  o << "### " << title << "\n\n";
  o << "Frames: " << s.frames << "; true occupied voxels: " << s.true_occupied
    << "; never observed: " << pct(s.true_occupied ? double(s.never_observed) / s.true_occupied : std::nan(""))
    << " %; outside mask_camera: " << pct(s.true_occupied ? double(s.outside_camera) / s.true_occupied : std::nan(""))
    << " %.\n\n";
  o << "| class | IoU % (all voxels) | IoU % (in mask_camera) |\n|---|---:|---:|\n";
  for (uint8_t c : s.classes().evaluated)
    o << "| " << s.classes().name_of(c) << " | " << pct(s.class_iou(c, false)) << " | " << pct(s.class_iou(c, true))
      << " |\n";
  o << "| **mIoU** | " << pct(s.miou(false)) << " | " << pct(s.miou(true)) << " |\n";
  o << "| **geometric IoU** | " << pct(s.geometric_iou(false)) << " | " << pct(s.geometric_iou(true)) << " |\n";
  if (s.vis_frames > 0) {
    o << "\nVisibility masks against the voxels the sensors truly see (" << s.vis_frames << " frames):\n\n"
      << "| mask | recall % | precision % |\n|---|---:|---:|\n";
    for (int m = 0; m < FidelityStats::kVis; ++m)
      o << "| " << FidelityStats::kVisNames[m] << " | " << pct(s.mask_recall(m)) << " | " << pct(s.mask_precision(m))
        << " |\n";
  }
  return o.str();
}

bool fidelity_available() { return HOCC_ANNOTATE_WITH_SIM != 0; }

void check_fidelity_possible(const Dataset& ds, const FidelityOptions& opt, bool allow_provenance_mismatch) {
  if (!fidelity_available())
    throw InputError("--fidelity: this hocc was built without the simulator (data/sim), which rebuilds the scenes");
  if (opt.frame_stride < 1)
    throw InputError("--fidelity-stride " + std::to_string(opt.frame_stride) + ": must be >= 1");
  if (!(opt.spacing_fraction > 0 && opt.spacing_fraction <= 0.5))
    throw InputError("--fidelity: the surface spacing fraction must be in (0, 0.5]");
#if HOCC_ANNOTATE_WITH_SIM
  sim::check_simulator_version(ds.root(), allow_provenance_mismatch);
#else
  (void)ds;
  (void)allow_provenance_mismatch;
#endif
}

FidelityStats measure_fidelity(const Dataset& ds, const std::string& clip_name, const FidelityOptions& opt,
                               Progress* progress) {
#if !HOCC_ANNOTATE_WITH_SIM
  (void)ds;
  (void)clip_name;
  (void)opt;
  (void)progress;
  throw InputError("--fidelity: this hocc was built without the simulator (data/sim), which rebuilds the scenes");
#else
  const ClipInfo& clip = ds.clip(clip_name);
  const GridSpec& grid = ds.grid();
  const sim::SimClip sc = sim::rebuild_clip(ds.root(), clip_name);
  if (size_t(sc.num_frames()) != clip.frames.size())
    throw InputError(clip_name + ": the rebuilt clip has " + std::to_string(sc.num_frames()) + " frames, clip.json " +
                     std::to_string(clip.frames.size()));
  if (opt.frame_stride < 1 || !(opt.spacing_fraction > 0 && opt.spacing_fraction <= 0.5))
    throw InputError("--fidelity: frame stride must be >= 1 and spacing fraction in (0, 0.5]");
  const double spacing = grid.voxel_m * opt.spacing_fraction;
  const Eigen::AlignedBox3d crop(grid.min_m, grid.max_m);
  std::vector<size_t> frames;
  for (size_t f = 0; f < clip.frames.size(); f += size_t(opt.frame_stride)) frames.push_back(f);
  const int threads = resolve_threads(opt.threads);
  std::vector<FidelityStats> per(threads, FidelityStats(ds.classes()));
  std::vector<RayTable> tables;
  for (const auto& c : ds.rig().cameras) tables.push_back(RayTable::build(c.model));
  // The mask_camera procedure (one ray per pixel) on each frame's true voxels: the definition's
  // ceiling, made here where the true voxels are (the visibility pass below needs the simulator
  // frame by frame).
  std::vector<std::vector<uint8_t> > ceilings(frames.size());
  std::mutex m;
  parallel_for(frames.size(), threads, 1, [&](size_t i, size_t, int t) {
    const size_t f = frames[i];
    const sim::SurfaceSamples s = sc.sample_frame(int(f), spacing, sim::SimClip::OutFrame::kEgo, crop);
    const std::vector<uint8_t> truth = voxelize_points(grid, ds.classes(), s.xyz_m, s.label);
    const OccupancyFrame a = ds.read_labels(clip_name, clip.frames[f].id);
    per[t].add(truth, a);
    ceilings[i].assign(grid.num_voxels(), 0);
    for (size_t c = 0; c < tables.size(); ++c)
      mark_camera_visible(grid, truth, ds.classes().free_id,
                          clip.frames[f].T_ego_from_rig * ds.rig().cameras[c].T_ego_from_cam, tables[c], &ceilings[i]);
    if (progress) {
      std::lock_guard<std::mutex> lk(m);
      progress->advance();
    }
  });
  FidelityStats all(ds.classes());
  for (const auto& p : per) all.merge(p);
  // Visibility truth, frame by frame (the ray casts use every core inside).
  const sim::DataConfig cfg = sim::config_from_provenance(ds.root());
  sim::FrameSimulator fsim(sc, ds.rig(), cfg);
  auto mark = [&grid](const sim::FrameSimulator::TrueRays& r, bool through_when_no_hit) {
    std::vector<uint8_t> m(grid.num_voxels(), 0);
    std::vector<Eigen::Vector3f> o, e;
    // A camera ray that meets nothing sees the whole grid along it; a beam without a surface
    // returns nothing and tells nothing.
    const float far = float((grid.max_m - grid.min_m).norm()) * 2.0f + 100.0f;
    for (size_t i = 0; i < r.t.size(); ++i) {
      if (r.t[i] < 0 && !through_when_no_hit) continue;
      o.push_back(r.origin[i]);
      e.push_back(r.origin[i] + r.dir[i] * (r.t[i] < 0 ? far : r.t[i]));
    }
    mark_lidar_rays(grid, o, e, &m);
    return m;
  };
  for (size_t i = 0; i < frames.size(); ++i) {
    const size_t f = frames[i];
    const std::vector<uint8_t> cam = mark(fsim.true_camera_rays(int(f)), true);
    const std::vector<uint8_t> lid = mark(fsim.true_lidar_rays(int(f)), false);
    all.add_visibility(cam, lid, ceilings[i], ds.read_labels(clip_name, clip.frames[f].id));
    std::vector<uint8_t>().swap(ceilings[i]);
  }
  return all;
#endif
}

FidelityStats write_fidelity_report(const Dataset& ds, const std::vector<std::string>& clips,
                                    const FidelityOptions& opt, const std::string& poses, int camera_stride,
                                    const std::filesystem::path& json_path) {
  size_t frames = 0;
  for (const auto& c : clips) frames += (ds.clip(c).frames.size() + opt.frame_stride - 1) / opt.frame_stride;
  const double spacing = ds.grid().voxel_m * opt.spacing_fraction;
  nlohmann::json j;
  j["dataset"] = ds.meta().name;
  j["poses"] = poses;
  j["voxel_m"] = ds.grid().voxel_m;
  j["sample_spacing_m"] = spacing;
  j["frame_stride"] = opt.frame_stride;
  j["camera_stride"] = camera_stride;
  char sp[32];
  std::snprintf(sp, sizeof sp, "%.3f", spacing);
  std::string md = "Poses: " + poses + ". True occupancy: mesh surfaces sampled every " + sp +
                   " m, majority vote per voxel (same tie rule). IoU in %; camera ray stride " +
                   std::to_string(camera_stride) + ".\n\n";
  FidelityStats all(ds.classes());
  Progress progress("fidelity", frames);
  for (const auto& c : clips) {
    const FidelityStats s = measure_fidelity(ds, c, opt, &progress);
    j["clips"][c] = s.to_json();
    md += fidelity_markdown(s, "clip " + c) + "\n";
    all.merge(s);
  }
  progress.finish();
  j["all"] = all.to_json();
  const auto head = md.find("\n\n") + 2;  // settings line first, then the overall table
  md = "# Annotation fidelity: " + ds.meta().name + "\n\n" + md.substr(0, head) + fidelity_markdown(all, "all clips") +
       "\n" + md.substr(head);
  std::filesystem::path md_path(json_path);
  md_path.replace_extension(".md");
  write_file_atomically(json_path, j.dump(2) + "\n");
  write_file_atomically(md_path, md);
  return all;
}

}  // namespace hocc::annotate
