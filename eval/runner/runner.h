// The training and inference runners behind `hocc train`, `hocc predict` and `hocc model-info`
// (docs/TRAINING.md). This header is torch-free so that the CLI files stay fast to compile; the
// torch code lives in eval/runner/*.cpp (frames.h is the torch-facing loader).
//
//   RUN_DIR/                      written by hocc train
//     config.yaml                 the model config, verbatim (hocc predict --run needs nothing else)
//     checkpoint.pt               model + AdamW state + step + RNG state (atomic; --resume)
//     model.pt                    final weights (torch::save of the model; written at the end)
//     loss.csv                    step, epoch, lr, total, focal, lovasz, sem_scal, geo_scal, aux, seconds
//     train.json                  summary: config text, seed, steps, final loss, wall time, params
//   PRED_DIR/<clip>/<frame>/labels.npz   written by hocc predict (`semantics`, dataset grid)
//   PRED_DIR/predict.json         frames, latency per frame (median, p90, mean), model source
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hocc {
class ConfigNode;
}

namespace hocc::runner {

/// The `train:` section of a model config (every key optional; defaults below).
struct TrainSettings {
  double lr = 2e-4;            ///< peak learning rate (AdamW)
  double weight_decay = 0.01;  ///< AdamW decoupled weight decay
  double beta1 = 0.9, beta2 = 0.999;
  int64_t epochs = 20;                   ///< passes over the train split
  int64_t max_steps = 0;                 ///< > 0: cap on the total number of steps (schedule length)
  int64_t warmup_steps = 200;            ///< linear warm-up from lr / warmup_steps to lr
  double min_lr_ratio = 0.001;           ///< cosine decays to lr * min_lr_ratio at the last step
  double grad_clip = 35.0;               ///< max global L2 norm of the gradients; 0 = off
  double ema_decay = 0;                  ///< > 0: model.pt and the in-training evaluations use the
                                         ///  exponential moving average of the weights (eval/runner/ema.h)
  int64_t batch_size = 1;                ///< parallel streams (each a sequence of whole clips)
  int64_t history_from_epoch = 2;        ///< 1-based epoch from which temporal fusion is on
  int64_t checkpoint_every = 100;        ///< steps between periodic checkpoints (at exact resume points)
  int64_t seed = -1;                     ///< data order / dropout seed; -1 = the config's root `seed`
  bool shuffle_clips = true;             ///< shuffle the clip order every epoch (seeded)
  bool motion_compensation = true;       ///< de-skew LiDAR points with their capture time
  std::string label_mask = "camera";     ///< camera | lidar | camera_and_lidar | none (outside -> ignore)
  int64_t cache_max_mb = 3072;           ///< decoded frames are kept in memory up to this estimate
  int64_t eval_every = 0;                ///< > 0: score the eval split every N steps (and at the end)
  std::string eval_split = "val";        ///< split of the in-training evaluation
  int64_t eval_frames_per_clip = 12;     ///< first frames of each clip of eval_split that are scored
  std::string eval_preset = "humanoid";  ///< metric preset (or metric-config .yaml) of that evaluation
  std::string init_from;                 ///< RUN_DIR of a finished run whose matching tensors start this
                                         ///  one (eval/runner/init_from.h); relative to the working folder
  std::string init_from_where;           ///< "file: train.init_from", for its errors
  std::vector<std::string> init_blocks;  ///< top-level blocks init_from copies; empty = every block that
                                         ///  matches (e.g. a pretrained camera branch without its untrained head)
  std::string init_blocks_where;         ///< "file: train.init_blocks", for its errors
  std::vector<std::string> freeze;       ///< top-level blocks (model-info's names) not trained: no
                                         ///  gradient, BatchNorm statistics fixed (eval mode)
  std::string freeze_where;              ///< "file: train.freeze", for its errors

  /// Reads the section; unknown keys and bad values are InputErrors naming file and key.
  static TrainSettings from_config(const ConfigNode& node);
};

/// One sample of one training step: frame `frame` of clip `clip` (indices into the clip list of
/// the split); `sequence_start` drops the sample's history.
struct StepItem {
  int clip = 0;
  int frame = 0;
  bool sequence_start = false;
  bool operator==(const StepItem& o) const {
    return clip == o.clip && frame == o.frame && sequence_start == o.sequence_start;
  }
};

/// The steps of one epoch (continuous-frame training, StreamPETR-style): the clips (shuffled with
/// `seed` and `epoch` when `shuffle`) are dealt to `batch` streams (each next clip to the stream
/// with the fewest frames); every step takes the next frame of every stream; a stream that is
/// exhausted starts over from its first clip. Steps per epoch = the longest stream.
std::vector<std::vector<StepItem>> epoch_schedule(const std::vector<int>& frames_per_clip, int64_t batch, uint64_t seed,
                                                  int64_t epoch, bool shuffle);

/// Learning rate at 0-based `step` of `total` steps: linear warm-up to `lr` over warmup_steps,
/// then cosine decay to lr * min_lr_ratio at step total - 1.
double learning_rate(const TrainSettings& s, int64_t step, int64_t total);

struct TrainOptions {
  std::filesystem::path config;  ///< model config YAML
  std::filesystem::path data;    ///< dataset root (labels.npz required for the train split)
  std::filesystem::path out;     ///< RUN_DIR
  bool resume = false;           ///< continue from RUN_DIR/checkpoint.pt
  int64_t stop_after_step = 0;   ///< > 0: stop (with a checkpoint) once this global step is done
  std::string split = "train";
  bool quiet = false;  ///< no progress output (tests)
};

struct TrainResult {
  int64_t steps_done = 0;   ///< global step reached
  int64_t total_steps = 0;  ///< schedule length
  bool finished = false;    ///< the whole schedule ran (model.pt and train.json written)
  int interrupted_by = 0;   ///< signal number when stopped by SIGINT / SIGTERM, else 0
  double final_loss = 0;
  double first_loss = 0;  ///< mean total loss of the first logged steps of this run
  double seconds = 0;
};

/// hocc train. Bad config / data -> InputError.
TrainResult train(const TrainOptions& opt);

struct PredictOptions {
  std::filesystem::path run;  ///< RUN_DIR of hocc train
  std::filesystem::path data;
  std::string split = "val";
  std::filesystem::path out;          ///< PRED_DIR (staged, renamed into place when complete)
  std::filesystem::path torchscript;  ///< optional TorchScript network standing in for the weights
  bool quiet = false;
};

struct PredictResult {
  int64_t frames = 0;
  double median_ms = 0;  ///< network latency per frame (forward + upsample + argmax)
  double mean_ms = 0;
  double p90_ms = 0;
};

/// hocc predict.
PredictResult predict(const PredictOptions& opt);

/// hocc model-info: the parameter / GFLOP table of a config on a synthetic frame. The grid,
/// classes and rig come from `data` when given, else the humanoid grid, `classes` (a built-in
/// class set name) and configs/rig/humanoid_head.yaml.
std::string model_info_report(const std::filesystem::path& config, const std::filesystem::path& data,
                              const std::string& classes, int64_t num_points);

}  // namespace hocc::runner
