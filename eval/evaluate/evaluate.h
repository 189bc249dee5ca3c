// Evaluating a set of predictions against a dataset's ground truth: frame discovery, the
// ground-truth side of each frame (labels, masks, ray origins from the clip's poses), and the
// whole loop behind `hocc eval`. The metrics library scores arrays and knows no dataset; this
// library is where a dataset on disk meets it, for the CLI and for the training runner's
// in-training evaluation alike.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/occupancy.h"
#include "data/dataset.h"
#include "metrics/evaluator.h"

namespace hocc::evaluate {

/// One ground-truth frame to score: where its labels are, and (dataset ground truth) its indices.
struct FrameRef {
  std::string clip, frame;
  std::filesystem::path labels;
  size_t clip_index = 0, frame_index = 0;  ///< into Dataset::clips() (dataset ground truth only)
  bool from_dataset = false;
};

/// Frames of a hocc dataset's split ("all" for every clip), in clip then frame order.
std::vector<FrameRef> dataset_frames(const Dataset& ds, const std::string& split);
/// Frames of an Occ3D-style tree GT_ROOT/<clip>/<frame>/labels.npz, sorted by clip and frame.
std::vector<FrameRef> tree_frames(const std::filesystem::path& gt_root);

/// RayIoU origins of a dataset frame (spec 2.1): the LiDAR positions of every frame of the same
/// clip, in this frame's ego frame (metres), filtered and capped as the metric config says.
std::vector<Eigen::Vector3d> dataset_ray_origins(const Dataset& ds, size_t clip_index, size_t frame_index,
                                                 const metrics::MetricConfig& cfg);

/// The ground-truth side of one frame, loaded and checked: labels and masks (as the metric
/// config's mask policy needs them) and the ray origins (the file's ray_origins, else from the
/// dataset's poses, else the config's fixed origins). `ds` may be null for a tree.
/// Bad or missing input -> InputError naming the frame and file.
struct GroundTruthFrame {
  OccupancyFrame occ;
  std::vector<Eigen::Vector3d> origins;
};
GroundTruthFrame load_ground_truth(const FrameRef& fr, const Dataset* ds, const metrics::MetricConfig& cfg);

/// Throws InputError (naming `where`) if a label is neither a class id of the config nor 255.
void check_labels(const std::vector<uint8_t>& labels, int num_ids, const std::string& where, const char* what);

/// `hocc eval` without the printing: scores PRED_ROOT against GT_ROOT.
struct EvaluateOptions {
  std::filesystem::path gt, pred;
  std::string preset, metric_config, shard, split;
  bool allow_missing = false;
  int threads = 0;
  bool verbose = false;  ///< name skipped frames on stderr
};
/// InputError naming the root when the ground-truth or the prediction root is not a folder:
/// what every frame (and every shard of a sharded evaluation) would fail on.
void check_eval_roots(const std::filesystem::path& gt, const std::filesystem::path& pred);
/// The RESULT.json of docs/METRICS.md. InputError for bad input (or when nothing was evaluated).
nlohmann::json evaluate_predictions(const EvaluateOptions& opt);

}  // namespace hocc::evaluate
