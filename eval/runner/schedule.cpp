// The train section, the continuous-frame schedule and the learning-rate curve (no torch here).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/config.h"
#include "eval/runner/runner.h"

namespace hocc::runner {

TrainSettings TrainSettings::from_config(const ConfigNode& n) {
  TrainSettings s;
  s.lr = n.get<double>("lr", s.lr);
  s.weight_decay = n.get<double>("weight_decay", s.weight_decay);
  if (n.has("betas")) {
    const auto b = n.get<std::vector<double>>("betas");
    if (b.size() != 2 || !(b[0] >= 0 && b[0] < 1 && b[1] >= 0 && b[1] < 1))
      n.fail_key("betas", "expected two values in [0, 1)");
    s.beta1 = b[0];
    s.beta2 = b[1];
  }
  s.epochs = n.get<int64_t>("epochs", s.epochs);
  s.max_steps = n.get<int64_t>("max_steps", s.max_steps);
  s.warmup_steps = n.get<int64_t>("warmup_steps", s.warmup_steps);
  s.min_lr_ratio = n.get<double>("min_lr_ratio", s.min_lr_ratio);
  s.grad_clip = n.get<double>("grad_clip", s.grad_clip);
  s.ema_decay = n.get<double>("ema_decay", s.ema_decay);
  s.batch_size = n.get<int64_t>("batch_size", s.batch_size);
  s.history_from_epoch = n.get<int64_t>("history_from_epoch", s.history_from_epoch);
  s.checkpoint_every = n.get<int64_t>("checkpoint_every", s.checkpoint_every);
  s.seed = n.get<int64_t>("seed", s.seed);
  s.shuffle_clips = n.get<bool>("shuffle_clips", s.shuffle_clips);
  s.motion_compensation = n.get<bool>("motion_compensation", s.motion_compensation);
  s.label_mask = n.get<std::string>("label_mask", s.label_mask);
  s.cache_max_mb = n.get<int64_t>("cache_max_mb", s.cache_max_mb);
  s.eval_every = n.get<int64_t>("eval_every", s.eval_every);
  s.eval_split = n.get<std::string>("eval_split", s.eval_split);
  s.eval_frames_per_clip = n.get<int64_t>("eval_frames_per_clip", s.eval_frames_per_clip);
  s.eval_preset = n.get<std::string>("eval_preset", s.eval_preset);
  s.init_from = n.get<std::string>("init_from", s.init_from);
  s.init_from_where = n.where("init_from");
  s.init_blocks = n.get<std::vector<std::string>>("init_blocks", s.init_blocks);
  s.init_blocks_where = n.where("init_blocks");
  if (!s.init_blocks.empty() && s.init_from.empty())
    throw InputError(where_what(s.init_blocks_where, "needs train.init_from (the run the blocks come from)"));
  s.freeze = n.get<std::vector<std::string>>("freeze", s.freeze);
  s.freeze_where = n.where("freeze");
  if (!(s.lr > 0 && std::isfinite(s.lr))) n.fail_key("lr", "must be a positive number");
  if (!(s.weight_decay >= 0)) n.fail_key("weight_decay", "must be >= 0");
  if (s.epochs < 1) n.fail_key("epochs", "must be >= 1");
  if (s.max_steps < 0) n.fail_key("max_steps", "must be >= 0 (0 = no cap)");
  if (s.warmup_steps < 0) n.fail_key("warmup_steps", "must be >= 0");
  if (!(s.min_lr_ratio >= 0 && s.min_lr_ratio <= 1)) n.fail_key("min_lr_ratio", "must be in [0, 1]");
  if (!(s.grad_clip >= 0)) n.fail_key("grad_clip", "must be >= 0 (0 = off)");
  if (!(s.ema_decay >= 0 && s.ema_decay < 1)) n.fail_key("ema_decay", "must be in [0, 1) (0 = off)");
  if (s.batch_size < 1 || s.batch_size > 64) n.fail_key("batch_size", "must be in 1..64");
  if (s.history_from_epoch < 1) n.fail_key("history_from_epoch", "must be >= 1 (1-based epoch)");
  if (s.checkpoint_every < 1) n.fail_key("checkpoint_every", "must be >= 1");
  if (s.seed < -1) n.fail_key("seed", "must be >= 0 (or -1 for the config's root seed)");
  if (s.cache_max_mb < 0) n.fail_key("cache_max_mb", "must be >= 0");
  if (s.eval_every < 0) n.fail_key("eval_every", "must be >= 0 (0 = off)");
  if (s.eval_frames_per_clip < 1) n.fail_key("eval_frames_per_clip", "must be >= 1");
  const std::vector<std::string> masks = {"camera", "lidar", "camera_and_lidar", "none"};
  if (std::find(masks.begin(), masks.end(), s.label_mask) == masks.end())
    n.fail_key("label_mask", "expected camera | lidar | camera_and_lidar | none, got '" + s.label_mask + "'");
  n.finish();
  return s;
}

std::vector<std::vector<StepItem>> epoch_schedule(const std::vector<int>& frames_per_clip, int64_t batch, uint64_t seed,
                                                  int64_t epoch, bool shuffle) {
  std::vector<int> order(frames_per_clip.size());
  std::iota(order.begin(), order.end(), 0);
  if (shuffle) {
    // Fisher-Yates with our own draws (std::shuffle's algorithm is library-defined).
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + uint64_t(epoch) * 0xBF58476D1CE4E5B9ull + 1);
    for (size_t i = order.size(); i > 1; --i) {
      const size_t j = size_t(rng() % i);
      std::swap(order[i - 1], order[j]);
    }
  }
  const size_t B = size_t(std::max<int64_t>(1, batch));
  std::vector<std::vector<StepItem>> streams(B);
  for (int c : order) {
    if (frames_per_clip[size_t(c)] <= 0) continue;
    size_t best = 0;
    for (size_t b = 1; b < B; ++b)
      if (streams[b].size() < streams[best].size()) best = b;
    for (int f = 0; f < frames_per_clip[size_t(c)]; ++f) streams[best].push_back({c, f, f == 0});
  }
  size_t steps = 0;
  for (const auto& s : streams) steps = std::max(steps, s.size());
  std::vector<std::vector<StepItem>> out(steps);
  for (size_t b = 0; b < B; ++b) {
    const auto& s = streams[b].empty() ? streams[0] : streams[b];  // fewer clips than streams: repeat
    for (size_t t = 0; t < steps; ++t) {
      StepItem it = s[t % s.size()];
      if (t > 0 && t % s.size() == 0) it.sequence_start = true;  // starting over
      out[t].push_back(it);
    }
  }
  return out;
}

double learning_rate(const TrainSettings& s, int64_t step, int64_t total) {
  if (s.warmup_steps > 0 && step < s.warmup_steps) return s.lr * double(step + 1) / double(s.warmup_steps);
  const double lr_min = s.lr * s.min_lr_ratio;
  const int64_t span = std::max<int64_t>(1, total - 1 - s.warmup_steps);
  const double p = std::clamp(double(step - s.warmup_steps) / double(span), 0.0, 1.0);
  return lr_min + (s.lr - lr_min) * 0.5 * (1.0 + std::cos(M_PI * p));
}

}  // namespace hocc::runner
