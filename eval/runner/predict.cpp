// hocc predict (sequential per clip with history; the trained weights or a TorchScript network)
// and hocc model-info.
#include <torch/script.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/progress.h"
#include "core/stats.h"
#include "eval/runner/frames.h"
#include "eval/runner/run_model.h"
#include "eval/runner/runner.h"
#include "baselines/baselines.h"

namespace fs = std::filesystem;

namespace hocc::runner {

namespace {

// Latency quantiles; 0 for an empty list (no frame predicted).
double quantile_or_0(const std::vector<double>& v, double q) { return v.empty() ? 0.0 : percentile(v, q); }

// TorchScript stand-in (docs/TRAINING.md "TorchScript input contract"):
//   forward(images [1, N, 3, H, W] float, points [P, 4] float, T_ego_from_cam [1, N, 4, 4] float64,
//           T_world_from_ego [1, 4, 4] float64, sequence_start [1] bool) -> logits [1, K, X', Y', Z']
torch::Tensor run_torchscript(torch::jit::script::Module& m, const models::FrameBatch& b, int64_t N, int64_t H,
                              int64_t W) {
  std::vector<torch::jit::IValue> in;
  in.emplace_back(b.images.defined() ? b.images : torch::zeros({1, N, 3, H, W}));
  in.emplace_back(b.points.empty() ? torch::zeros({0, 4}) : b.points[0]);
  in.emplace_back(b.T_ego_from_cam);
  in.emplace_back(b.T_world_from_ego);
  in.emplace_back(b.sequence_start);
  torch::jit::IValue out = m.forward(in);
  if (out.isTensor()) return out.toTensor();
  if (out.isTuple() && !out.toTuple()->elements().empty() && out.toTuple()->elements()[0].isTensor())
    return out.toTuple()->elements()[0].toTensor();
  throw std::runtime_error("not a tensor");
}

}  // namespace

PredictResult predict(const PredictOptions& opt) {
  const Dataset ds = Dataset::open(opt.data);
  const std::vector<std::string> clips = ds.split(opt.split);
  if (clips.empty())
    throw InputError(where_what((ds.root() / "dataset.yaml").string(), "split '" + opt.split + "' has no clips"));
  models::ModelContext ctx{ds.grid(), ds.classes().num_ids(), ds.classes().free_id, ds.classes().ignore_id};
  const bool use_script = !opt.torchscript.empty();
  RunModel run = load_run_model(opt.run, ctx, use_script ? RunWeights::kNone : RunWeights::kModelOrCheckpoint);
  const std::shared_ptr<models::OccupancyModel> model = run.model;
  const TrainSettings& ts = run.train;

  std::string source;
  torch::jit::script::Module script;
  if (use_script) {
    if (!fs::exists(opt.torchscript)) throw InputError(where_what(opt.torchscript.string(), "no such file"));
    try {
      script = torch::jit::load(opt.torchscript.string());
    } catch (const c10::Error& e) {
      throw InputError(
          where_what(opt.torchscript.string(), std::string("not a TorchScript module: ") + e.what_without_backtrace()));
    }
    script.eval();
    source = "torchscript:" + fs::absolute(opt.torchscript).string();
  } else {
    source = fs::absolute(run.weights).string();
  }
  model->eval();
  model->set_history_enabled(true);
  model->reset_history();

  LoaderOptions lo;
  lo.image_size = model->image_size();
  lo.undistort_images = model->undistorted_input();
  lo.output_stride = model->output_stride();
  lo.motion_compensation = ts.motion_compensation;
  lo.need_labels = false;
  lo.cache_max_mb = 0;
  FrameLoader loader(ds, clips, lo);
  const auto& dims = ds.grid().dims;
  const int64_t N = int64_t(ds.rig().cameras.size());

  StagingDir stage(opt.out, "predictions");
  size_t total_frames = 0;
  for (int n : loader.frames_per_clip()) total_frames += size_t(n);
  Progress progress("predict", total_frames, "frames");
  std::vector<double> lat_ms, load_ms;
  nlohmann::json per_clip = nlohmann::json::object();
  torch::NoGradGuard no_grad;
  for (int c = 0; c < int(clips.size()); ++c) {
    const ClipInfo& ci = loader.clip_info(c);
    model->reset_history();
    for (int f = 0; f < int(ci.frames.size()); ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      const FrameSample s = loader.get(c, f);
      const models::FrameBatch b = loader.collate({s}, {f == 0});
      const auto t1 = std::chrono::steady_clock::now();
      torch::Tensor logits;
      if (use_script) {
        try {
          logits = run_torchscript(script, b, N, lo.image_size.second, lo.image_size.first);
        } catch (const std::exception& e) {
          throw InputError(
              where_what(opt.torchscript.string(), "failed on " + ci.name + "/" + ci.frames[size_t(f)].id +
                                                       " (see the input contract in docs/TRAINING.md): " + e.what()));
        }
      } else {
        logits = model->forward(b).logits;
      }
      if (logits.dim() != 5 || logits.size(0) != 1 || logits.size(1) != ctx.num_classes || logits.size(2) <= 0 ||
          dims.x() % logits.size(2) != 0)
        throw InputError(where_what(use_script ? opt.torchscript.string() : (opt.run / "config.yaml").string(),
                                    "logits of shape " + c10::str(logits.sizes()) + " do not fit [1, " +
                                        std::to_string(ctx.num_classes) + ", X', Y', Z'] on the dataset grid"));
      const int64_t st = dims.x() / logits.size(2);
      if (logits.size(3) * st != dims.y() || logits.size(4) * st != dims.z())
        throw InputError(where_what(use_script ? opt.torchscript.string() : (opt.run / "config.yaml").string(),
                                    "logits " + c10::str(logits.sizes()) +
                                        " are not the dataset grid coarsened by one "
                                        "stride on every axis"));
      const torch::Tensor labels = labels_from_logits(logits, st)[0];
      const auto t2 = std::chrono::steady_clock::now();
      OccupancyFrame occ;
      occ.dims = dims;
      occ.semantics.assign(labels.data_ptr<uint8_t>(), labels.data_ptr<uint8_t>() + labels.numel());
      write_occupancy(stage.path() / ci.name / ci.frames[size_t(f)].id / "labels.npz", occ);
      lat_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      load_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      progress.advance();
    }
    per_clip[ci.name] = ci.frames.size();
  }
  progress.finish();
  PredictResult r;
  r.frames = int64_t(lat_ms.size());
  r.median_ms = quantile_or_0(lat_ms, 0.5);
  r.p90_ms = quantile_or_0(lat_ms, 0.9);
  for (double v : lat_ms) r.mean_ms += v / double(std::max<size_t>(1, lat_ms.size()));
  const nlohmann::json j = {
      {"run", fs::absolute(opt.run).string()},
      {"model", model->name()},
      {"weights", source},
      {"dataset", fs::absolute(ds.root()).string()},
      {"split", opt.split},
      {"clips", per_clip},
      {"frames", r.frames},
      {"latency_ms",
       {{"median", r.median_ms},
        {"p90", r.p90_ms},
        {"mean", r.mean_ms},
        {"what", "forward + argmax + nearest upsampling to the dataset grid, batch 1, history on"}}},
      {"load_ms", {{"median", quantile_or_0(load_ms, 0.5)}}},
      {"threads", torch::get_num_threads()}};
  write_file_atomically(stage.path() / "predict.json", j.dump(1) + "\n");
  stage.commit();
  if (!opt.quiet)
    std::fprintf(stderr, "predict: %lld frames, latency median %.1f ms (p90 %.1f ms) -> %s\n", (long long)r.frames,
                 r.median_ms, r.p90_ms, opt.out.c_str());
  return r;
}

std::string model_info_report(const fs::path& config, const fs::path& data, const std::string& classes,
                              int64_t num_points) {
  models::ModelContext ctx;
  Rig rig;
  if (!data.empty()) {
    const Dataset ds = Dataset::open(data);
    ctx = {ds.grid(), ds.classes().num_ids(), ds.classes().free_id, ds.classes().ignore_id};
    rig = ds.rig();
  } else {
    const ClassSet cs = ClassSet::builtin(classes);
    ctx = {GridSpec::humanoid(), cs.num_ids(), cs.free_id, cs.ignore_id};
    rig = Rig::load(config_dir() / "rig" / "humanoid_head.yaml");
  }
  baselines::register_baselines();
  const auto model = models::load_model(config.string(), ctx);
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  for (const auto& c : rig.cameras) {
    cams.push_back(c.model);
    T.push_back(c.T_ego_from_cam);
  }
  const auto info = models::model_info(*model, models::synthetic_batch(*model, ctx, cams, T, 1, num_points, 1));
  std::string out = model->name() + " (" + config.string() + "), grid " + ctx.grid.describe() + ", " +
                    std::to_string(ctx.num_classes) + " classes, " + std::to_string(num_points) +
                    " LiDAR points, batch 1\n";
  return out + models::format_model_info(info);
}

}  // namespace hocc::runner
