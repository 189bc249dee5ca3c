// hocc train: AdamW + cosine schedule with linear warm-up, continuous-frame training (sequential
// per clip, temporal fusion from `history_from_epoch`), atomic checkpoints every N steps and on
// SIGINT / SIGTERM, exact --resume, loss.csv and train.json (docs/TRAINING.md).
#include <ATen/CPUGeneratorImpl.h>
#include <torch/csrc/autograd/profiler_legacy.h>

#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config_base.h"
#include "core/config.h"
#include "core/hash.h"
#include "core/progress.h"
#include "eval/runner/ema.h"
#include "eval/runner/frames.h"
#include "eval/runner/init_from.h"
#include "eval/runner/val_eval.h"
#include "eval/runner/runner.h"
#include "baselines/baselines.h"
#include "models/losses.h"

namespace fs = std::filesystem;

namespace hocc::runner {

namespace {

volatile std::sig_atomic_t g_signal = 0;
void on_stop_signal(int sig) { g_signal = sig; }

// Installs SIGINT / SIGTERM handlers for its lifetime (the loop checks g_signal between steps).
class SignalGuard {
 public:
  SignalGuard() {
    g_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

torch::Tensor rng_state() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get_state();
}

void set_rng_state(const torch::Tensor& s) {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(s);
}

double item_or_zero(const torch::Tensor& t) { return t.defined() ? t.item<double>() : 0.0; }

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--";
  const long v = long(s + 0.5);
  char b[32];
  if (v >= 3600) std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", v / 3600, (v / 60) % 60, v % 60);
  else std::snprintf(b, sizeof b, "%ld:%02ld", v / 60, v % 60);
  return b;
}

const char* kCsvHeader = "step,epoch,lr,total,focal,lovasz,sem_scal,geo_scal,aux,seconds";
const char* kEvalHeader = "step,mIoU,geometric_IoU,RayIoU,frames,seconds";

// metrics.csv as [{step, mIoU, geometric_IoU, RayIoU}] (NaN cells as null).
nlohmann::json eval_points(const fs::path& path) {
  nlohmann::json out = nlohmann::json::array();
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    auto val = [](const std::string& s) {
      const double v = std::strtod(s.c_str(), nullptr);
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
    };
    out.push_back({{"step", std::stoll(f.at(0))},
                   {"mIoU", val(f.at(1))},
                   {"geometric_IoU", val(f.at(2))},
                   {"RayIoU", val(f.at(3))}});
  }
  return out;
}

// Rows of a CSV (header first) whose first field (the step) is <= `step`.
std::string csv_up_to(const fs::path& path, const char* header, int64_t step) {
  std::string kept = std::string(header) + "\n";
  if (!fs::exists(path)) return kept;
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line))
    if (!line.empty() && std::stoll(line.substr(0, line.find(','))) <= step) kept += line + "\n";
  return kept;
}

// The train.json keys that every run has, learned or counted (docs/TRAINING.md).
nlohmann::json run_summary(const TrainOptions& opt, const std::string& cfg_text, const Dataset& ds,
                           const std::vector<std::string>& clips, size_t frames, const models::OccupancyModel& model) {
  return {{"model", model.name()},
          {"method", models::model_entry(model.name()).display_name},
          {"modality", model.modality()},
          {"config_file", opt.config.string()},
          {"config_text", cfg_text},
          {"dataset", fs::absolute(ds.root()).string()},
          {"split", opt.split},
          {"clips", clips},
          {"frames", frames},
          {"threads", torch::get_num_threads()},
          {"resumed", opt.resume},
          {"loss_csv", "loss.csv"},
          {"weights", "model.pt"}};
}

}  // namespace

// A non-learned reference predictor (models::OccupancyModel::learned() false): one pass over the
// split in clip order, counting, then the same RUN_DIR files as a training run (no checkpoint,
// loss.csv with its header only), so that predict and hocc run treat it like any model.
TrainResult fit_reference(const TrainOptions& opt, const std::string& cfg_text, const Dataset& ds,
                          const std::vector<std::string>& clips, size_t frames, models::OccupancyModel& model,
                          FrameLoader& loader) {
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path run = opt.out;
  if (!opt.resume && fs::exists(run / "model.pt"))
    throw InputError(where_what(run.string(), "already holds a training run (choose a new --out)"));
  fs::create_directories(run);
  write_file_atomically(run / "config.yaml", cfg_text);
  write_file_atomically(run / "loss.csv", std::string(kCsvHeader) + "\n");
  const std::vector<int> per_clip = loader.frames_per_clip();
  torch::NoGradGuard no_grad;
  for (size_t c = 0; c < per_clip.size(); ++c)
    for (int f = 0; f < per_clip[c]; ++f) {
      std::vector<FrameSample> s{loader.get(int(c), f)};
      model.observe(loader.collate(s, {f == 0}), FrameLoader::targets(s));
    }
  model.finish_fit();
  write_atomically(run / "model.pt", [&](const fs::path& tmp) { torch::save(model.shared_from_this(), tmp.string()); });
  TrainResult res;
  res.finished = true;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json summary = run_summary(opt, cfg_text, ds, clips, frames, model);
  summary.update({{"steps", 0}, {"learned", false}, {"wall_seconds", res.seconds}, {"params", 0}});
  write_file_atomically(run / "train.json", summary.dump(1) + "\n");
  if (!opt.quiet)
    std::fprintf(stderr, "train: %s is not learned: counted %zu frames in %.1f s, %s\n", model.name().c_str(), frames,
                 res.seconds, (run / "model.pt").c_str());
  return res;
}

TrainResult train(const TrainOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const std::string cfg_text = resolve_config_text(opt.config);
  const ConfigNode root = ConfigNode::parse(cfg_text, opt.config.string());
  const Dataset ds = Dataset::open(opt.data);
  models::ModelContext ctx{ds.grid(), ds.classes().num_ids(), ds.classes().free_id, ds.classes().ignore_id};
  baselines::register_baselines();
  auto model = models::create_model(root, ctx);
  const models::LossConfig loss_cfg =
      root.has("loss") ? models::LossConfig::from_config(root.child("loss")) : models::LossConfig{};
  const TrainSettings ts = root.has("train") ? TrainSettings::from_config(root.child("train")) : TrainSettings{};
  const int64_t root_seed = root.get<int64_t>("seed", 0);
  root.finish();
  const uint64_t seed = uint64_t(ts.seed >= 0 ? ts.seed : root_seed);

  // Data: every frame of the split must be labelled.
  const std::vector<std::string> clips = ds.split(opt.split);
  if (clips.empty())
    throw InputError(where_what((ds.root() / "dataset.yaml").string(), "split '" + opt.split + "' has no clips"));
  size_t frames = 0;
  for (const auto& c : clips)
    for (const auto& f : ds.clip(c).frames) {
      if (!ds.has_labels(c, f.id))
        throw InputError(
            where_what(ds.labels_path(c, f.id).string(),
                       "missing (training needs labels; run `hocc annotate --data " + ds.root().string() + "` first)"));
      ++frames;
    }
  LoaderOptions lo;
  lo.image_size = model->image_size();
  lo.undistort_images = model->undistorted_input();
  lo.output_stride = model->output_stride();
  lo.motion_compensation = ts.motion_compensation;
  lo.label_mask = ts.label_mask;
  lo.cache_max_mb = ts.cache_max_mb;
  FrameLoader loader(ds, clips, lo);

  if (!model->learned()) return fit_reference(opt, cfg_text, ds, clips, frames, *model, loader);

  // train.init_from: before RUN_DIR is made, so that a bad source leaves nothing behind; a resumed
  // run has the weights in its checkpoint.
  nlohmann::json init_info;
  if (!ts.init_from.empty()) {
    init_info = {{"run", fs::absolute(ts.init_from).lexically_normal().string()}};
    if (!opt.resume) {
      const InitFromReport r =
          init_from_run(*model, ts.init_from, ctx, ts.init_from_where, ts.init_blocks, ts.init_blocks_where);
      init_info.update({{"weights", fs::absolute(r.weights).lexically_normal().string()},
                        {"weights_fnv1a", r.weights_hash},
                        {"tensors_copied", r.copied},
                        {"tensors", r.tensors},
                        {"elements_copied", r.elements},
                        {"elements", r.total_elements},
                        {"blocks", ts.init_blocks},
                        {"blocks_not_copied", r.kept}});
      if (!opt.quiet) {
        std::string kept;
        for (const auto& k : r.kept) kept += (kept.empty() ? "" : ", ") + k;
        std::fprintf(stderr, "train: init_from %s: %lld of %lld tensors (%.1f%% of the weights) copied%s%s\n",
                     ts.init_from.c_str(), (long long)r.copied, (long long)r.tensors,
                     100.0 * double(r.elements) / double(std::max<int64_t>(1, r.total_elements)),
                     kept.empty() ? "" : "; initialised as new: ", kept.c_str());
      }
    }
  }

  // train.freeze: the named blocks keep the weights they start with (e.g. an image branch of
  // init_from) and their normalisation statistics; the optimizer sees the other parameters
  // only. Resolved, like init_from, before RUN_DIR is made.
  std::vector<std::shared_ptr<torch::nn::Module>> frozen;
  for (const auto& name : ts.freeze) {
    const std::shared_ptr<torch::nn::Module> block = model_block(*model, name, ts.freeze_where);
    for (auto& p : block->parameters()) p.set_requires_grad(false);
    frozen.push_back(block);
  }
  std::vector<torch::Tensor> trained;
  for (const auto& p : model->parameters())
    if (p.requires_grad()) trained.push_back(p);
  if (trained.empty()) throw InputError(where_what(ts.freeze_where, "leaves no parameter to train"));

  // The whole schedule up front: epochs x steps, each step B samples.
  std::vector<std::vector<std::vector<StepItem>>> sched;
  std::vector<int64_t> epoch_first;
  int64_t total = 0;
  for (int64_t e = 0; e < ts.epochs; ++e) {
    sched.push_back(epoch_schedule(loader.frames_per_clip(), ts.batch_size, seed, e, ts.shuffle_clips));
    epoch_first.push_back(total);
    total += int64_t(sched.back().size());
  }
  if (ts.max_steps > 0) total = std::min(total, ts.max_steps);
  auto locate = [&](int64_t step) {  // global step -> (epoch, index)
    int64_t e = 0;
    while (e + 1 < ts.epochs && epoch_first[size_t(e + 1)] <= step) ++e;
    return std::make_pair(e, step - epoch_first[size_t(e)]);
  };
  auto history_on = [&](int64_t e) { return e + 1 >= ts.history_from_epoch; };
  // A checkpoint before `step` resumes exactly when that step needs no history.
  auto exact_point = [&](int64_t step) {
    if (step >= total) return true;
    const auto [e, i] = locate(step);
    if (i == 0 || !history_on(e)) return true;
    for (const auto& it : sched[size_t(e)][size_t(i)])
      if (!it.sequence_start) return false;
    return true;
  };

  // RUN_DIR.
  const fs::path run = opt.out;
  const fs::path ckpt_path = run / "checkpoint.pt", model_path = run / "model.pt", csv_path = run / "loss.csv";
  const fs::path eval_path = run / "metrics.csv";
  std::unique_ptr<ValEvaluator> val;
  if (ts.eval_every > 0)
    val = std::make_unique<ValEvaluator>(ds, ts.eval_split, int(ts.eval_frames_per_clip), ts.eval_preset, lo);
  if (!opt.resume) {
    if (fs::exists(ckpt_path) || fs::exists(model_path))
      throw InputError(where_what(run.string(),
                                  "already holds a training run (pass --resume to continue it, "
                                  "or choose a new --out)"));
    fs::create_directories(run);
    write_file_atomically(run / "config.yaml", cfg_text);
  } else {
    if (!fs::exists(ckpt_path)) throw InputError(where_what(ckpt_path.string(), "no checkpoint to resume from"));
    if (fs::exists(run / "config.yaml") && read_file(run / "config.yaml") != cfg_text)
      throw InputError(where_what(opt.config.string(),
                                  "differs from " + (run / "config.yaml").string() + " of the run being resumed"));
  }

  auto training_mode = [&] {
    model->train();
    for (auto& f : frozen) f->eval();
  };
  torch::optim::AdamW optim(
      trained, torch::optim::AdamWOptions(ts.lr).betas({ts.beta1, ts.beta2}).weight_decay(ts.weight_decay));
  torch::manual_seed(seed);  // dropout draws
  std::unique_ptr<WeightAverage> ema;
  if (ts.ema_decay > 0) ema = std::make_unique<WeightAverage>(*model, ts.ema_decay);

  // The dataset's identity is its dataset.yaml (name, grid, clips, provenance: seed and commit),
  // so that another dataset whose clip names and frame counts match is not resumed on.
  nlohmann::json sig = {{"clips", clips},
                        {"frames_per_clip", loader.frames_per_clip()},
                        {"total_steps", total},
                        {"seed", seed},
                        {"dataset", fnv1a_hex(read_file(ds.root() / "dataset.yaml"))}};
  int64_t step = 0;
  double seconds_before = 0;
  bool resumed_inexact = false;
  std::vector<double> totals;  // total loss per step (for the summary)
  if (opt.resume) {
    try {  // a truncated or foreign file: one line naming it, not libtorch's trace
      torch::serialize::InputArchive a;
      a.load_from(ckpt_path.string());
      c10::IValue meta_iv;
      a.read("meta", meta_iv);
      const auto meta = nlohmann::json::parse(meta_iv.toStringRef());
      nlohmann::json expected = sig;
      if (!meta.at("signature").contains("dataset")) expected.erase("dataset");  // written before the key existed
      if (meta.at("signature") != expected)
        throw InputError(where_what(ckpt_path.string(), "was written for another dataset, split or schedule (" +
                                                            meta.at("signature").dump() + ")"));
      torch::serialize::InputArchive am, ao;
      a.read("model", am);
      model->load(am);
      a.read("optimizer", ao);
      optim.load(ao);
      if (ema) {
        torch::serialize::InputArchive ae;
        if (!a.try_read("ema", ae))
          throw InputError(
              where_what(ckpt_path.string(), "has no weight average (train.ema_decay was off when it was written)"));
        ema->load(ae);
      }
      torch::Tensor rng;
      a.read("rng", rng);
      set_rng_state(rng);
      step = meta.at("step").get<int64_t>();
      seconds_before = meta.at("seconds").get<double>();
      resumed_inexact = !meta.at("history_exact").get<bool>();
    } catch (const c10::Error& e) {
      throw InputError(
          where_what(ckpt_path.string(), std::string("cannot resume from it: ") + e.what_without_backtrace()));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(where_what(ckpt_path.string(), std::string("has a malformed meta record: ") + e.what()));
    }
    // Keep the loss rows up to the checkpoint.
    std::string kept = std::string(kCsvHeader) + "\n";
    if (fs::exists(csv_path)) {
      std::istringstream in(read_file(csv_path));
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        if (line.empty()) continue;
        const int64_t s = std::stoll(line.substr(0, line.find(',')));
        if (s > step) continue;
        kept += line + "\n";
        size_t p = 0;
        for (int k = 0; k < 3; ++k) p = line.find(',', p) + 1;
        totals.push_back(std::stod(line.substr(p, line.find(',', p) - p)));
      }
    }
    write_file_atomically(csv_path, kept);
    if (val) write_file_atomically(eval_path, csv_up_to(eval_path, kEvalHeader, step));
    if (resumed_inexact && !opt.quiet)
      std::fprintf(stderr,
                   "hocc train: the checkpoint was taken mid-sequence with temporal fusion on; the "
                   "history restarts at step %lld (not bit-identical to an uninterrupted run)\n",
                   (long long)step);
  } else {
    write_file_atomically(csv_path, std::string(kCsvHeader) + "\n");
    if (val) write_file_atomically(eval_path, std::string(kEvalHeader) + "\n");
  }
  auto evaluate_now = [&](int64_t at_step, bool history_after) {
    if (ema) ema->swap();  // score the averaged weights, then train on
    const ValPoint p = val->run(*model, at_step, history_after);
    training_mode();  // the evaluation leaves every block in training mode
    if (ema) ema->swap();
    char row[160];
    std::snprintf(row, sizeof row, "%lld,%.6f,%.6f,%.6f,%lld,%.3f\n", (long long)at_step, p.miou, p.geometric_iou,
                  p.ray_iou, (long long)p.frames, p.seconds);
    std::FILE* f = std::fopen(eval_path.c_str(), "a");
    if (!f) throw InputError(where_what(eval_path.string(), "cannot open for writing"));
    std::fputs(row, f);
    std::fclose(f);
    if (!opt.quiet && !Progress::interactive())
      std::fprintf(stderr, "train: step %lld: %s mIoU %.3f, geometric IoU %.3f, RayIoU %.3f (%lld frames, %.1f s)\n",
                   (long long)at_step, ts.eval_split.c_str(), p.miou, p.geometric_iou, p.ray_iou, (long long)p.frames,
                   p.seconds);
  };

  int64_t last_ckpt = step;
  double run_seconds = 0;
  auto t_start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count(); };
  auto save_checkpoint = [&](int64_t at_step) {
    torch::serialize::OutputArchive a, am, ao;
    model->save(am);
    optim.save(ao);
    a.write("model", am);
    a.write("optimizer", ao);
    if (ema) {
      torch::serialize::OutputArchive ae;
      ema->save(ae);
      a.write("ema", ae);
    }
    a.write("rng", rng_state());
    const nlohmann::json meta = {{"step", at_step},
                                 {"seconds", seconds_before + elapsed()},
                                 {"history_exact", exact_point(at_step)},
                                 {"signature", sig}};
    a.write("meta", c10::IValue(meta.dump()));
    write_atomically(ckpt_path, [&](const fs::path& tmp) { a.save_to(tmp.string()); });
    last_ckpt = at_step;
  };

  SignalGuard signals;
  std::FILE* csv = std::fopen(csv_path.c_str(), "a");
  if (!csv) throw InputError(where_what(csv_path.string(), "cannot open for writing"));
  const bool live = !opt.quiet && Progress::interactive();
  auto last_draw = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  TrainResult res;
  res.total_steps = total;
  const int64_t start_step = step;
  const int64_t stop_at = opt.stop_after_step > 0 ? std::min(total, opt.stop_after_step) : total;
  const int64_t E = ts.epochs;
  training_mode();
  int64_t cur_epoch = -1;
  double first_sum = 0;
  int first_n = 0;
  // $HOCC_PROFILE=FILE: torch's operator profile of 5 steps after 10 warm-up steps, as a Chrome
  // trace (a developer's tool: where a step's time goes; docs/TRAINING.md, *Speed*).
  const char* profile_path = std::getenv("HOCC_PROFILE");
  std::unique_ptr<torch::autograd::profiler::RecordProfile> profile;
  try {
    while (step < stop_at && !g_signal) {
      if (profile_path && *profile_path && step == start_step + 10)
        profile = std::make_unique<torch::autograd::profiler::RecordProfile>(std::string(profile_path));
      if (profile && step == start_step + 15) profile.reset();
      const auto [e, i] = locate(step);
      if (e != cur_epoch) {
        cur_epoch = e;
        model->set_history_enabled(history_on(e));
        model->reset_history();
      }
      const auto& items = sched[size_t(e)][size_t(i)];
      std::vector<FrameSample> samples;
      std::vector<bool> starts;
      for (const auto& it : items) {
        samples.push_back(loader.get(it.clip, it.frame));
        starts.push_back(it.sequence_start || (step == start_step && resumed_inexact));
      }
      models::FrameBatch batch = loader.collate(samples, starts);
      const torch::Tensor target = FrameLoader::targets(samples);
      batch.labels = target;
      const double lr = learning_rate(ts, step, total);
      for (auto& g : optim.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
      optim.zero_grad();
      const models::ModelOutput out = model->forward(batch);
      const models::LossTerms t = models::occupancy_loss(out.logits, target, loss_cfg, ctx.free_id, ctx.ignore_id);
      const torch::Tensor loss = out.aux_loss.defined() ? t.total + out.aux_loss : t.total;
      const double tot = loss.item<double>();
      if (!std::isfinite(tot))
        throw std::runtime_error("loss is not finite at step " + std::to_string(step) +
                                 " (try a lower train.lr or a smaller train.grad_clip)");
      loss.backward();
      if (ts.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), ts.grad_clip);
      optim.step();
      ++step;
      if (ema) ema->update(step);
      totals.push_back(tot);
      if (first_n < 5) {
        first_sum += tot;
        ++first_n;
      }
      const double secs = seconds_before + elapsed();
      std::fprintf(csv, "%lld,%lld,%.6g,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f\n", (long long)step, (long long)(e + 1), lr,
                   tot, item_or_zero(t.focal), item_or_zero(t.lovasz), item_or_zero(t.sem_scal),
                   item_or_zero(t.geo_scal), item_or_zero(out.aux_loss), secs);
      std::fflush(csv);
      const double rate = double(step - start_step) / std::max(1e-9, elapsed());
      const auto now = std::chrono::steady_clock::now();
      if (live && (now - last_draw > std::chrono::milliseconds(200) || step == stop_at)) {
        last_draw = now;
        std::fprintf(stderr,
                     "\r\033[Ktrain  step %lld/%lld  epoch %lld/%lld  loss %.4f (focal %.3f lovasz %.3f sem %.3f "
                     "geo %.3f)  lr %.2e  %.2f it/s  ETA %s",
                     (long long)step, (long long)total, (long long)(e + 1), (long long)E, tot, item_or_zero(t.focal),
                     item_or_zero(t.lovasz), item_or_zero(t.sem_scal), item_or_zero(t.geo_scal), lr, rate,
                     fmt_duration(double(stop_at - step) / std::max(1e-9, rate)).c_str());
      }
      if (!opt.quiet && !live && (step == stop_at || locate(step).first != e)) {
        std::fprintf(stderr, "train: epoch %lld/%lld done at step %lld/%lld, loss %.4f, %.2f it/s\n",
                     (long long)(e + 1), (long long)E, (long long)step, (long long)total, tot, rate);
      }
      if (val && (step % ts.eval_every == 0 || step == total)) evaluate_now(step, history_on(e));
      if (step < stop_at && step - last_ckpt >= ts.checkpoint_every && exact_point(step)) save_checkpoint(step);
    }
  } catch (...) {
    std::fclose(csv);
    throw;
  }
  std::fclose(csv);
  if (live) std::fprintf(stderr, "\n");
  run_seconds = elapsed();
  if (step != last_ckpt || step == start_step) save_checkpoint(step);

  res.steps_done = step;
  res.interrupted_by = int(g_signal);
  res.finished = step >= total;
  res.seconds = run_seconds;
  res.first_loss = first_n ? first_sum / first_n : 0;
  const size_t tail = std::min<size_t>(10, totals.size());
  for (size_t k = totals.size() - tail; k < totals.size(); ++k) res.final_loss += totals[k] / double(tail);
  if (res.finished) {
    if (ema) ema->swap();  // model.pt holds the averaged weights
    write_atomically(model_path, [&](const fs::path& tmp) {
      torch::save(std::static_pointer_cast<torch::nn::Module>(model), tmp.string());
    });
    nlohmann::json summary = run_summary(opt, cfg_text, ds, clips, frames, *model);
    summary.update({{"seed", seed},
                    {"steps", step},
                    {"epochs", ts.epochs},
                    {"batch_size", ts.batch_size},
                    {"lr", ts.lr},
                    {"ema_decay", ts.ema_decay},
                    {"history_from_epoch", ts.history_from_epoch},
                    {"init_from", init_info},
                    {"freeze", ts.freeze},
                    {"final_loss", res.final_loss},
                    {"first_loss", totals.empty() ? 0.0 : totals.front()},
                    {"wall_seconds", seconds_before + run_seconds},
                    {"seconds_per_step", (seconds_before + run_seconds) / double(std::max<int64_t>(1, step))},
                    {"params", models::count_parameters(*model)},
                    {"frames_cached", loader.caching()},
                    {"eval", val ? nlohmann::json{{"every", ts.eval_every},
                                                  {"split", ts.eval_split},
                                                  {"frames", val->frames()},
                                                  {"preset", ts.eval_preset},
                                                  {"csv", "metrics.csv"},
                                                  {"points", eval_points(eval_path)}}
                                 : nlohmann::json()}});
    write_file_atomically(run / "train.json", summary.dump(1) + "\n");
  }
  if (!opt.quiet) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (res.interrupted_by)
      std::fprintf(stderr, "train: stopped by signal %d at step %lld/%lld; checkpoint %s (resume with --resume)\n",
                   res.interrupted_by, (long long)step, (long long)total, ckpt_path.c_str());
    else if (step == start_step)  // resumed from a checkpoint of the finished schedule
      std::fprintf(stderr, "train: no steps left (the checkpoint is at step %lld/%lld), %s\n", (long long)step,
                   (long long)total, res.finished ? model_path.c_str() : ckpt_path.c_str());
    else
      std::fprintf(stderr, "train: %lld/%lld steps in %.1f s (%.1f s with loading), loss %.4f -> %.4f, %s\n",
                   (long long)(step - start_step), (long long)total, run_seconds, wall, res.first_loss, res.final_loss,
                   res.finished ? model_path.c_str() : ckpt_path.c_str());
  }
  return res;
}

}  // namespace hocc::runner
