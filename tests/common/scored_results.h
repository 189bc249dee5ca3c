// Result documents of `hocc eval` with real per-clip counts on a tiny grid, for the tests of
// paired comparisons (metrics/compare.h) and of the report's difference tables. Header-only;
// the test that includes it links hocc_metrics.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "metrics/evaluator.h"

namespace hocc::test {

/// A 8 x 8 x 2 grid of 0.5 m voxels, classes free / a / b, no mask, one fixed ray origin.
inline metrics::MetricConfig tiny_metric_config() {
  metrics::MetricConfig c;
  c.preset = "tiny";
  c.grid = GridSpec::from_range({-2, -2, 0}, {2, 2, 1}, 0.5);
  c.class_names = {"free", "a", "b"};
  c.free_id = 0;
  c.evaluated = {1, 2};
  c.mask = metrics::MaskPolicy::kNone;
  c.fixed_origins = {{0.1, 0.0, 0.5}};
  c.bootstrap_resamples = 20;
  return c;
}

/// The result of frames 0..frames-1 evaluated as shard `shard` of `of` (frame f in shard f % of):
/// frame f is frame id "f" of clip prefix + f / per_clip, its ray origin (0.1, 0, 0.5) m unless
/// `fill(f, in)` sets others; `fill` points `in` at the frame's arrays, which must outlive the call.
inline nlohmann::json evaluate_frames(const metrics::MetricConfig& c, int frames, int per_clip,
                                      const std::function<void(int, metrics::FrameInput&)>& fill, int shard = 0,
                                      int of = 1, const std::string& prefix = "clip") {
  metrics::Evaluator e(c);
  if (of > 1) e.set_shard(std::to_string(shard) + "/" + std::to_string(of));
  for (int f = 0; f < frames; ++f) {
    if (f % of != shard) continue;
    metrics::FrameInput in;
    in.clip = prefix + std::to_string(f / per_clip);
    in.frame = std::to_string(f);
    in.origins = {{0.1, 0.0, 0.5}};
    fill(f, in);
    e.add_frame(in, 1);
  }
  return e.result();
}

/// The result of `clips` clips (named prefix + index) of 3 frames each against a fixed ground
/// truth; a voxel's prediction is wrong (its class shifted by one) where wrong(voxel, frame) holds.
inline nlohmann::json scored_result(const metrics::MetricConfig& c, int clips,
                                    const std::function<bool(size_t, int)>& wrong, const std::string& prefix = "val_") {
  const size_t n = c.grid.num_voxels();
  std::vector<uint8_t> g(n), p(n);
  const auto fill = [&](int f, metrics::FrameInput& in) {
    for (size_t i = 0; i < n; ++i) {
      g[i] = (i * 7 + size_t(f)) % 5 < 2 ? uint8_t(1 + (i + size_t(f)) % 2) : 0;
      p[i] = wrong(i, f) ? uint8_t((g[i] + 1) % 3) : g[i];
    }
    in.gt = g.data();
    in.pred = p.data();
  };
  return evaluate_frames(c, 3 * clips, 3, fill, 0, 1, prefix);
}

/// Wrong on (rate + frame) % of the voxels, the voxels chosen by `salt`: the error differs from
/// clip to clip, so a bootstrap over clips has spread.
inline std::function<bool(size_t, int)> wrong_at_rate(int rate, int salt) {
  return [rate, salt](size_t i, int f) { return (i * 13 + size_t(f) * 7 + size_t(salt)) % 100 < size_t(rate + f); };
}

}  // namespace hocc::test
