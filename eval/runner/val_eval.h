// In-training evaluation (`train.eval_every`): the model scored on the first frames of each
// validation clip every N steps, for learning curves. The frames run in clip order with the
// temporal history on and the model in eval mode, exactly as `hocc predict` runs them; metrics
// are those of `hocc eval` (the metric preset's mIoU, geometric IoU and RayIoU) on that subset.
#pragma once

#include <string>
#include <vector>

#include "data/dataset.h"
#include "eval/evaluate/evaluate.h"
#include "eval/runner/frames.h"
#include "models/model.h"

namespace hocc::runner {

struct ValPoint {
  int64_t step = 0;
  double miou = 0, geometric_iou = 0, ray_iou = 0;  ///< fractions (NaN when undefined)
  int64_t frames = 0;
  double seconds = 0;  ///< wall time of this evaluation
};

class ValEvaluator {
 public:
  /// `split` of `ds` (e.g. "val"), the first `frames_per_clip` frames of each of its clips, scored
  /// with metric preset `preset` (a preset name, or a metric-config file ending in .yaml). The loader follows the
  /// model's input options.
  ValEvaluator(const Dataset& ds, const std::string& split, int frames_per_clip, const std::string& preset,
               const LoaderOptions& model_inputs);
  /// Runs the model on the subset (eval mode, history on, no gradients) and scores it; restores
  /// the model's training mode and history switch, and leaves its history reset.
  ValPoint run(models::OccupancyModel& model, int64_t step, bool history_enabled_after);
  int64_t frames() const { return int64_t(frames_.size()); }

 private:
  const Dataset& ds_;
  metrics::MetricConfig cfg_;
  std::vector<std::string> clips_;
  std::vector<std::vector<evaluate::FrameRef>> frames_by_clip_;
  std::vector<evaluate::FrameRef> frames_;
  std::vector<evaluate::GroundTruthFrame> truth_;  ///< loaded once, in frames_ order
  FrameLoader loader_;
};

}  // namespace hocc::runner
