// hocc eval: mIoU / RayIoU of predictions against ground truth (docs/METRICS.md).
//
//   hocc eval --gt GT_ROOT --pred PRED_ROOT [--preset occ3d|humanoid|... | --metric-config FILE]
//             --out RESULT.json [--shard i/N] [--allow-missing] [--threads N]
//
// GT_ROOT is a hocc dataset (dataset.yaml; origins from the clip's poses) or an Occ3D-style tree
// GT_ROOT/<clip>/<frame>/labels.npz. Predictions: PRED_ROOT/<clip>/<frame>/labels.npz or
// PRED_ROOT/<clip>/<frame>.npz (key `semantics`). Bad input is an InputError naming the frame
// (exit 2); with --allow-missing such frames are skipped and listed in the result. RESULT.json is
// written atomically at the end, so a failed run leaves nothing behind.
#include <algorithm>
#include <iostream>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "core/progress.h"
#include "data/dataset.h"
#include "eval/commands.h"
#include "metrics/evaluator.h"

namespace fs = std::filesystem;

namespace hocc::cli {

namespace {

struct EvalArgs {
  std::string gt, pred, preset, metric_config, out, shard, split;
  bool allow_missing = false;
  int threads = 0;
};

struct FrameRef {
  std::string clip, frame;
  fs::path labels;
  size_t clip_index = 0, frame_index = 0;  // into the dataset's clips (dataset GT only)
};

std::pair<size_t, size_t> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t a = 0, b = 0;
    const size_t i = std::stoul(s.substr(0, slash), &a);
    const size_t n = std::stoul(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1 || n == 0 || i >= n) throw std::invalid_argument("");
    return {i, n};
  } catch (const std::exception&) {
    throw InputError("--shard '" + s + "': expected i/N with 0 <= i < N");
  }
}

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

void check_labels(const std::vector<uint8_t>& v, int num_ids, const std::string& where, const char* what) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] >= num_ids && v[i] != 255)
      throw InputError(where + ": " + what + " label " + std::to_string(int(v[i])) + " at voxel " + std::to_string(i) +
                       " is outside the class set (0.." + std::to_string(num_ids - 1) + " or 255)");
}

void run_eval(const EvalArgs& a, CommandContext& ctx) {
  if (!a.preset.empty() && !a.metric_config.empty()) throw InputError("give either --preset or --metric-config, not both");
  const fs::path gt_root(a.gt), pred_root(a.pred);
  if (!fs::is_directory(gt_root)) throw InputError(a.gt + ": ground-truth root is not a folder");
  if (!fs::is_directory(pred_root)) throw InputError(a.pred + ": prediction root is not a folder");
  const bool is_ds = Dataset::is_dataset(gt_root);
  std::unique_ptr<Dataset> ds;
  if (is_ds) ds = std::make_unique<Dataset>(Dataset::open(gt_root));
  metrics::MetricConfig cfg = !a.metric_config.empty() ? metrics::MetricConfig::load(a.metric_config)
                                                       : metrics::MetricConfig::preset_named(a.preset.empty() ? (is_ds ? "humanoid" : "occ3d") : a.preset);
  if (ds && ds->grid() != cfg.grid)
    throw InputError(a.gt + ": dataset grid " + ds->grid().describe() + " differs from the metric grid " + cfg.grid.describe());
  // frames
  std::vector<FrameRef> frames;
  if (!a.split.empty() && !ds) throw InputError("--split " + a.split + ": splits need a hocc dataset as --gt");
  if (ds) {
    const std::vector<std::string> split = ds->split(a.split.empty() ? "all" : a.split);
    const std::set<std::string> in_split(split.begin(), split.end());
    for (size_t c = 0; c < ds->clips().size(); ++c)
      for (size_t f = 0; f < ds->clips()[c].frames.size(); ++f) {
        const auto& clip = ds->clips()[c];
        if (!in_split.count(clip.name)) continue;
        frames.push_back({clip.name, clip.frames[f].id, ds->labels_path(clip.name, clip.frames[f].id), c, f});
      }
  } else {
    for (const auto& clip : sorted_dirs(gt_root))
      for (const auto& frame : sorted_dirs(gt_root / clip))
        if (fs::exists(gt_root / clip / frame / "labels.npz"))
          frames.push_back({clip, frame, gt_root / clip / frame / "labels.npz"});
  }
  if (frames.empty()) throw InputError(a.gt + ": no <clip>/<frame>/labels.npz found");
  size_t shard_i = 0, shard_n = 1;
  if (!a.shard.empty()) std::tie(shard_i, shard_n) = parse_shard(a.shard);

  metrics::Evaluator ev(cfg);
  if (!a.shard.empty()) ev.set_shard(a.shard);
  const bool need_cam = cfg.mask == metrics::MaskPolicy::kCamera || cfg.mask == metrics::MaskPolicy::kCameraAndLidar;
  const bool need_lidar = cfg.mask == metrics::MaskPolicy::kLidar || cfg.mask == metrics::MaskPolicy::kCameraAndLidar;
  size_t todo = 0;
  for (size_t k = 0; k < frames.size(); ++k) todo += (k % shard_n == shard_i);
  Progress prog("eval", todo);
  for (size_t k = 0; k < frames.size(); ++k) {
    if (k % shard_n != shard_i) continue;
    const FrameRef& fr = frames[k];
    const std::string where = fr.clip + "/" + fr.frame;
    try {
      if (!fs::exists(fr.labels)) throw InputError(where + ": ground truth " + fr.labels.string() + " is missing");
      const fs::path pp = find_pred(pred_root, fr.clip, fr.frame);
      if (pp.empty())
        throw InputError(where + ": prediction missing (looked for " + (pred_root / fr.clip / fr.frame / "labels.npz").string() +
                         " and " + (pred_root / fr.clip / (fr.frame + ".npz")).string() + ")");
      const OccupancyFrame g = read_occupancy(fr.labels, cfg.grid.dims, false);
      if (need_cam && g.mask_camera.empty()) throw InputError(where + ": " + fr.labels.string() + " has no mask_camera (mask policy " + to_string(cfg.mask) + ")");
      if (need_lidar && g.mask_lidar.empty()) throw InputError(where + ": " + fr.labels.string() + " has no mask_lidar (mask policy " + to_string(cfg.mask) + ")");
      const OccupancyFrame p = read_occupancy(pp, cfg.grid.dims, false);
      check_labels(g.semantics, cfg.num_ids(), where + ": " + fr.labels.string(), "ground-truth");
      check_labels(p.semantics, cfg.num_ids(), where + ": " + pp.string(), "predicted");
      metrics::FrameInput in;
      in.clip = fr.clip;
      in.frame = fr.frame;
      in.gt = g.semantics.data();
      in.pred = p.semantics.data();
      in.mask_camera = g.mask_camera.empty() ? nullptr : g.mask_camera.data();
      in.mask_lidar = g.mask_lidar.empty() ? nullptr : g.mask_lidar.data();
      if (cfg.rays) {
        if (!g.ray_origins.empty()) {
          in.origins = g.ray_origins;
        } else if (ds) {
          // LiDAR positions of every frame of the clip in the current ego frame (spec 2.1)
          const auto& clip = ds->clips()[fr.clip_index];
          const Transform lidar = ds->rig().lidar.T_ego_from_lidar;
          std::vector<Eigen::Matrix4d> G;
          for (const auto& f : clip.frames) G.push_back((f.T_world_from_ego * f.T_ego_from_rig * lidar).matrix());
          const Eigen::Matrix4d E = (clip.frames[fr.frame_index].T_ego_from_rig * lidar).matrix();
          in.origins = metrics::ego_pose_origins(G, fr.frame_index, E, cfg.origin_limit_m, cfg.max_origins);
        } else if (!cfg.fixed_origins.empty()) {
          in.origins = cfg.fixed_origins;
        } else {
          throw InputError(where + ": " + fr.labels.string() +
                           " has no ray_origins, GT_ROOT is not a hocc dataset (no poses) and the metric config has no rays.fixed_origins");
        }
      }
      ev.add_frame(in, a.threads);
    } catch (const InputError& e) {
      if (!a.allow_missing) throw;
      ev.add_skipped(e.what());
      if (ctx.verbose) std::cerr << "hocc eval: skipped " << e.what() << "\n";
    }
    prog.advance();
  }
  prog.finish();
  const nlohmann::json r = ev.result();
  if (r["frames"]["evaluated"].get<uint64_t>() == 0) throw InputError("no frame could be evaluated (all skipped)");
  write_file_atomically(a.out, r.dump(1) + "\n");
  std::cout << metrics::format_table(r);
  std::cout << "wrote " << a.out << "\n";
}

}  // namespace

void register_eval(CLI::App& app, CommandContext& ctx) {
  auto* cmd = app.add_subcommand("eval", "mIoU and RayIoU of predictions against ground truth (exact Occ3D / SparseOcc metrics)");
  auto a = std::make_shared<EvalArgs>();
  cmd->add_option("--gt", a->gt, "Ground truth: hocc dataset or GT_ROOT/<clip>/<frame>/labels.npz")->required();
  cmd->add_option("--pred", a->pred, "Predictions: PRED_ROOT/<clip>/<frame>/labels.npz or <clip>/<frame>.npz")->required();
  cmd->add_option("--preset", a->preset, "Metric preset (configs/metrics/<name>.yaml: occ3d, humanoid, humanoid-rig-lidar); default humanoid for a dataset, occ3d otherwise");
  cmd->add_option("--metric-config", a->metric_config, "Metric configuration YAML (docs/METRICS.md)");
  cmd->add_option("--out", a->out, "RESULT.json")->required();
  cmd->add_option("--shard", a->shard, "Evaluate only frames k with k % N == i (i/N); merge with `hocc merge`");
  cmd->add_option("--split", a->split, "With a hocc dataset as --gt: evaluate only this split's clips (train, val, ...; default all)");
  cmd->add_flag("--allow-missing", a->allow_missing, "Skip frames with missing / malformed files (counted in the result)");
  cmd->add_option("--threads", a->threads, "Ray casting threads (0 = all cores)");
  cmd->callback([a, &ctx]() { run_eval(*a, ctx); });
}

}  // namespace hocc::cli
