#include "eval/evaluate/evaluate.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <set>

#include "core/error.h"
#include "core/progress.h"

namespace fs = std::filesystem;

namespace hocc::evaluate {

namespace {

std::vector<std::string> sorted_dirs(const fs::path& p) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(p))
    if (e.is_directory()) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

fs::path find_pred(const fs::path& root, const std::string& clip, const std::string& frame) {
  const fs::path a = root / clip / frame / "labels.npz";
  if (fs::exists(a)) return a;
  const fs::path b = root / clip / (frame + ".npz");
  if (fs::exists(b)) return b;
  return {};
}

}  // namespace

void check_labels(const std::vector<uint8_t>& v, int num_ids, const std::string& where, const char* what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] >= num_ids && v[i] != 255)
      throw InputError(where + ": " + what + " label " + std::to_string(int(v[i])) + " at voxel " + std::to_string(i) +
                       " is outside the class set (0.." + std::to_string(num_ids - 1) + " or 255)");
}

std::vector<FrameRef> dataset_frames(const Dataset& ds, const std::string& split) {
  const std::vector<std::string> names = ds.split(split.empty() ? "all" : split);
  const std::set<std::string> in_split(names.begin(), names.end());
  std::vector<FrameRef> frames;
  for (size_t c = 0; c < ds.clips().size(); ++c) {
    const auto& clip = ds.clips()[c];
    if (!in_split.count(clip.name)) continue;
    for (size_t f = 0; f < clip.frames.size(); ++f)
      frames.push_back({clip.name, clip.frames[f].id, ds.labels_path(clip.name, clip.frames[f].id), c, f, true});
  }
  return frames;
}

std::vector<FrameRef> tree_frames(const fs::path& gt_root) {
  std::vector<FrameRef> frames;
  for (const auto& clip : sorted_dirs(gt_root))
    for (const auto& frame : sorted_dirs(gt_root / clip))
      if (fs::exists(gt_root / clip / frame / "labels.npz"))
        frames.push_back({clip, frame, gt_root / clip / frame / "labels.npz"});
  return frames;
}

std::vector<Eigen::Vector3d> dataset_ray_origins(const Dataset& ds, size_t clip_index, size_t frame_index,
                                                 const metrics::MetricConfig& cfg) {
  const auto& clip = ds.clips()[clip_index];
  const Transform lidar = ds.rig().lidar.T_ego_from_lidar;
  std::vector<Eigen::Matrix4d> G;
  for (const auto& f : clip.frames) G.push_back((f.T_world_from_ego * f.T_ego_from_rig * lidar).matrix());
  const Eigen::Matrix4d E = (clip.frames[frame_index].T_ego_from_rig * lidar).matrix();
  return metrics::ego_pose_origins(G, frame_index, E, cfg.origin_limit_m, cfg.max_origins);
}

GroundTruthFrame load_ground_truth(const FrameRef& fr, const Dataset* ds, const metrics::MetricConfig& cfg) {
  const std::string where = fr.clip + "/" + fr.frame;
  const bool need_cam = cfg.mask == metrics::MaskPolicy::kCamera || cfg.mask == metrics::MaskPolicy::kCameraAndLidar;
  const bool need_lidar = cfg.mask == metrics::MaskPolicy::kLidar || cfg.mask == metrics::MaskPolicy::kCameraAndLidar;
  if (!fs::exists(fr.labels)) throw InputError(where + ": ground truth " + fr.labels.string() + " is missing");
  GroundTruthFrame g;
  g.occ = read_occupancy(fr.labels, cfg.grid.dims, false);
  if (need_cam && g.occ.mask_camera.empty())
    throw InputError(where + ": " + fr.labels.string() + " has no mask_camera (mask policy " + to_string(cfg.mask) +
                     ")");
  if (need_lidar && g.occ.mask_lidar.empty())
    throw InputError(where + ": " + fr.labels.string() + " has no mask_lidar (mask policy " + to_string(cfg.mask) +
                     ")");
  check_labels(g.occ.semantics, cfg.num_ids(), where + ": " + fr.labels.string(), "ground-truth");
  if (cfg.rays) {
    if (!g.occ.ray_origins.empty()) {
      g.origins = g.occ.ray_origins;
    } else if (ds && fr.from_dataset) {
      g.origins = dataset_ray_origins(*ds, fr.clip_index, fr.frame_index, cfg);
    } else if (!cfg.fixed_origins.empty()) {
      g.origins = cfg.fixed_origins;
    } else {
      throw InputError(where + ": " + fr.labels.string() +
                       " has no ray_origins, GT_ROOT is not a hocc dataset (no poses) and the metric config has no "
                       "rays.fixed_origins");
    }
  }
  return g;
}

void check_eval_roots(const fs::path& gt, const fs::path& pred) {
  if (!fs::is_directory(gt)) throw InputError(gt.string() + ": ground-truth root is not a folder");
  if (!fs::is_directory(pred)) throw InputError(pred.string() + ": prediction root is not a folder");
}

nlohmann::json evaluate_predictions(const EvaluateOptions& a) {
  if (!a.preset.empty() && !a.metric_config.empty())
    throw InputError("give either --preset or --metric-config, not both");
  check_eval_roots(a.gt, a.pred);
  const bool is_ds = Dataset::is_dataset(a.gt);
  std::unique_ptr<Dataset> ds;
  if (is_ds) ds = std::make_unique<Dataset>(Dataset::open(a.gt));
  metrics::MetricConfig cfg =
      !a.metric_config.empty()
          ? metrics::MetricConfig::load(a.metric_config)
          : metrics::MetricConfig::preset_named(a.preset.empty() ? (is_ds ? "humanoid" : "occ3d") : a.preset);
  if (ds && ds->grid() != cfg.grid)
    throw InputError(a.gt.string() + ": dataset grid " + ds->grid().describe() + " differs from the metric grid " +
                     cfg.grid.describe());
  if (!a.split.empty() && !ds) throw InputError("--split " + a.split + ": splits need a hocc dataset as --gt");
  const std::vector<FrameRef> frames = ds ? dataset_frames(*ds, a.split) : tree_frames(a.gt);
  if (frames.empty()) throw InputError(a.gt.string() + ": no <clip>/<frame>/labels.npz found");
  size_t shard_i = 0, shard_n = 1;
  if (!a.shard.empty()) std::tie(shard_i, shard_n) = metrics::parse_shard(a.shard);

  metrics::Evaluator ev(cfg);
  if (!a.shard.empty()) ev.set_shard(a.shard);
  size_t todo = 0;
  for (size_t k = 0; k < frames.size(); ++k) todo += (k % shard_n == shard_i);
  Progress prog("eval", todo);
  for (size_t k = 0; k < frames.size(); ++k) {
    if (k % shard_n != shard_i) continue;
    const FrameRef& fr = frames[k];
    const std::string where = fr.clip + "/" + fr.frame;
    try {
      if (!fs::exists(fr.labels)) throw InputError(where + ": ground truth " + fr.labels.string() + " is missing");
      const fs::path pp = find_pred(a.pred, fr.clip, fr.frame);
      if (pp.empty())
        throw InputError(where + ": prediction missing (looked for " +
                         (a.pred / fr.clip / fr.frame / "labels.npz").string() + " and " +
                         (a.pred / fr.clip / (fr.frame + ".npz")).string() + ")");
      const GroundTruthFrame g = load_ground_truth(fr, ds.get(), cfg);
      const OccupancyFrame p = read_occupancy(pp, cfg.grid.dims, false);
      check_labels(p.semantics, cfg.num_ids(), where + ": " + pp.string(), "predicted");
      metrics::FrameInput in;
      in.clip = fr.clip;
      in.frame = fr.frame;
      in.gt = g.occ.semantics.data();
      in.pred = p.semantics.data();
      in.mask_camera = g.occ.mask_camera.empty() ? nullptr : g.occ.mask_camera.data();
      in.mask_lidar = g.occ.mask_lidar.empty() ? nullptr : g.occ.mask_lidar.data();
      in.inst_gt = g.occ.instances.empty() ? nullptr : g.occ.instances.data();
      in.inst_pred = p.instances.empty() ? nullptr : p.instances.data();
      in.origins = g.origins;
      ev.add_frame(in, a.threads);
    } catch (const InputError& e) {
      if (!a.allow_missing) throw;
      ev.add_skipped(e.what());
      if (a.verbose) std::cerr << "hocc eval: skipped " << e.what() << "\n";
    }
    prog.advance();
  }
  prog.finish();
  nlohmann::json r = ev.result();
  if (r["frames"]["evaluated"].get<uint64_t>() == 0) throw InputError("no frame could be evaluated (all skipped)");
  return r;
}

}  // namespace hocc::evaluate
