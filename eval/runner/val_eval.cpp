#include "eval/runner/val_eval.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace hocc::runner {

namespace {

LoaderOptions unlabelled(LoaderOptions o) {
  o.need_labels = false;  // the ground truth is read by the evaluator, unmasked
  return o;
}

std::vector<std::string> split_clips(const Dataset& ds, const std::string& split) {
  const std::vector<std::string> c = ds.split(split);
  if (c.empty())
    throw InputError(
        where_what((ds.root() / "dataset.yaml").string(), "train.eval_every: split '" + split + "' has no clips"));
  return c;
}

double num(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

ValEvaluator::ValEvaluator(const Dataset& ds, const std::string& split, int frames_per_clip, const std::string& preset,
                           const LoaderOptions& model_inputs)
    : ds_(ds),
      cfg_(preset.size() > 5 && preset.compare(preset.size() - 5, 5, ".yaml") == 0
               ? metrics::MetricConfig::load(preset)
               : metrics::MetricConfig::preset_named(preset)),
      clips_(split_clips(ds, split)),
      loader_(ds, clips_, unlabelled(model_inputs)) {
  if (ds.grid() != cfg_.grid)
    throw InputError(where_what((ds.root() / "dataset.yaml").string(),
                                "train.eval_preset '" + preset + "': grid " + cfg_.grid.describe() +
                                    " is not the dataset's " + ds.grid().describe()));
  const std::vector<evaluate::FrameRef> all = evaluate::dataset_frames(ds, split);
  frames_by_clip_.resize(clips_.size());
  for (size_t c = 0; c < clips_.size(); ++c)
    for (const auto& fr : all)
      if (fr.clip == clips_[c] && int(frames_by_clip_[c].size()) < frames_per_clip) frames_by_clip_[c].push_back(fr);
  for (const auto& v : frames_by_clip_)
    for (const auto& fr : v) {
      frames_.push_back(fr);
      truth_.push_back(evaluate::load_ground_truth(fr, &ds, cfg_));
    }
}

ValPoint ValEvaluator::run(models::OccupancyModel& model, int64_t step, bool history_enabled_after) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool was_training = model.is_training();
  model.eval();
  model.set_history_enabled(true);
  metrics::Evaluator ev(cfg_);
  const auto& dims = ds_.grid().dims;
  size_t k = 0;
  {
    torch::NoGradGuard no_grad;
    for (size_t c = 0; c < frames_by_clip_.size(); ++c) {
      model.reset_history();
      for (size_t f = 0; f < frames_by_clip_[c].size(); ++f, ++k) {
        const models::FrameBatch b = loader_.collate({loader_.get(int(c), int(f))}, {f == 0});
        const torch::Tensor logits = model.forward(b).logits;
        const torch::Tensor labels = labels_from_logits(logits, dims.x() / logits.size(2))[0];
        const evaluate::GroundTruthFrame& g = truth_[k];
        metrics::FrameInput in;
        in.clip = frames_[k].clip;
        in.frame = frames_[k].frame;
        in.gt = g.occ.semantics.data();
        in.pred = labels.data_ptr<uint8_t>();
        in.mask_camera = g.occ.mask_camera.empty() ? nullptr : g.occ.mask_camera.data();
        in.mask_lidar = g.occ.mask_lidar.empty() ? nullptr : g.occ.mask_lidar.data();
        in.origins = g.origins;
        ev.add_frame(in);
      }
    }
  }
  model.reset_history();
  model.set_history_enabled(history_enabled_after);
  if (was_training) model.train();
  const nlohmann::json r = ev.result();
  ValPoint p;
  p.step = step;
  p.miou = num(r["mIoU"]);
  p.geometric_iou = num(r["geometric_IoU"]);
  p.ray_iou = num(r.value("RayIoU", nlohmann::json()));
  p.frames = int64_t(frames_.size());
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

}  // namespace hocc::runner
