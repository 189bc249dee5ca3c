#include "models/model.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/config.h"
#include "core/error.h"
#include "models/humanoidocc.h"
#include "models/losses.h"

namespace hocc::models {

int64_t FrameBatch::batch_size() const {
  if (images.defined()) return images.size(0);
  if (!points.empty()) return int64_t(points.size());
  if (T_world_from_ego.defined()) return T_world_from_ego.size(0);
  throw std::invalid_argument("FrameBatch: no images, points or poses");
}

torch::Tensor FrameBatch::pose_or_identity() const {
  if (T_world_from_ego.defined()) return T_world_from_ego;
  return torch::eye(4, torch::kDouble).unsqueeze(0).expand({batch_size(), 4, 4});
}

namespace {
std::map<std::string, ModelEntry>& registry() {
  static std::map<std::string, ModelEntry> r;
  return r;
}
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

void read_image_size(const ConfigNode& node, int64_t* w, int64_t* h) {
  if (!node.has("image_size")) return;
  auto s = get_int_list(node, "image_size");
  if (s.size() != 2 || s[0] < 32 || s[1] < 32) node.fail_key("image_size", "expected [W, H], each >= 32");
  *w = s[0];
  *h = s[1];
}

int64_t read_output_stride(const ConfigNode& node, const GridSpec& grid, int64_t fallback) {
  const int64_t s = node.get<int64_t>("output_stride", fallback);
  if (s != 1 && s != 2 && s != 4) node.fail_key("output_stride", "expected 1, 2 or 4");
  const auto& d = grid.dims;
  if (d.x() % s || d.y() % s || d.z() % s)
    node.fail_key("output_stride", "the grid " + grid.describe() + " is not a whole number of strides on every axis");
  return s;
}

int64_t read_bev_stride(const ConfigNode& node, const GridSpec& grid, int64_t output_stride) {
  const int64_t s = node.get<int64_t>("bev_stride", output_stride);
  const int64_t f = s / output_stride;
  if (s % output_stride || (f != 1 && f != 2 && f != 4))
    node.fail_key("bev_stride", "expected output_stride x 1, 2 or 4 (" + std::to_string(output_stride) + ", " +
                                    std::to_string(2 * output_stride) + " or " + std::to_string(4 * output_stride) +
                                    ")");
  if (grid.dims.x() % s || grid.dims.y() % s)
    node.fail_key("bev_stride", "the grid " + grid.describe() + " is not a whole number of BEV cells along x and y");
  return s;
}

namespace {
void register_builtin() {
  static std::once_flag once;
  std::call_once(once, [] { register_humanoidocc(); });
}
}  // namespace

void register_model(ModelEntry entry) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  const std::string name = entry.name;
  registry()[name] = std::move(entry);
}

std::vector<std::string> registered_models() {
  register_builtin();
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> names;
  for (const auto& kv : registry()) names.push_back(kv.first);
  return names;
}

ModelEntry model_entry(const std::string& name) {
  register_builtin();
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known;
    for (const auto& kv : registry()) known += (known.empty() ? "" : ", ") + kv.first;
    throw InputError("unknown model '" + name + "' (known: " + known + ")");
  }
  return it->second;
}

std::shared_ptr<OccupancyModel> create_model(const ConfigNode& cfg, const ModelContext& ctx) {
  if (ctx.num_classes < 2) throw InputError(cfg.where() + ": the class set needs at least 2 classes");
  const std::string name = cfg.get<std::string>("model");
  ModelFactory f;
  try {
    f = model_entry(name).factory;
  } catch (const InputError& e) {
    cfg.fail_key("model", e.what());
  }
  torch::manual_seed(cfg.get<uint64_t>("seed", 0));
  ConfigNode net = cfg.child("network");
  std::shared_ptr<OccupancyModel> m = f(net, ctx);
  net.finish();
  return m;
}

std::shared_ptr<OccupancyModel> load_model(const std::string& yaml_path, const ModelContext& ctx) {
  ConfigNode root = ConfigNode::load_file(yaml_path);
  auto m = create_model(root, ctx);
  // Sections other than the network belong to the runners; read (and so accept) them here.
  if (root.has("loss")) LossConfig::from_config(root.child("loss"));
  root.has("train");
  root.finish();
  return m;
}

std::vector<BlockInfo> model_info(OccupancyModel& model, const FrameBatch& batch) {
  const bool was_training = model.is_training();
  model.eval();
  model.reset_history();
  auto& mc = MacCounter::get();
  mc.start();
  {
    torch::NoGradGuard ng;
    model.forward(batch);
  }
  mc.stop();
  model.reset_history();
  model.train(was_training);
  std::vector<BlockInfo> out;
  auto children = model.named_children();
  std::map<std::string, int64_t> params;
  for (const auto& kv : children) params[kv.key()] = count_parameters(*kv.value());
  int64_t own = 0;
  for (const auto& p : model.named_parameters(false)) own += p.value().numel();
  for (const auto& b : model.blocks()) {
    BlockInfo bi{b, params.count(b) ? params[b] : 0, 0};
    if (mc.macs().count(b)) bi.gflops = 2e-9 * double(mc.macs().at(b));
    out.push_back(bi);
  }
  if (own > 0) out.push_back(BlockInfo{"(model parameters)", own, 0});
  for (const auto& kv : mc.macs())
    if (std::find(model.blocks().begin(), model.blocks().end(), kv.first) == model.blocks().end())
      out.push_back(BlockInfo{kv.first, 0, 2e-9 * double(kv.second)});
  return out;
}

std::string format_model_info(const std::vector<BlockInfo>& info) {
  std::ostringstream os;
  char line[160];
  std::snprintf(line, sizeof line, "%-22s %14s %12s\n", "block", "params", "GFLOPs");
  os << line;
  int64_t tp = 0;
  double tf = 0;
  for (const auto& b : info) {
    std::snprintf(line, sizeof line, "%-22s %14lld %12.3f\n", b.name.c_str(), (long long)b.params, b.gflops);
    os << line;
    tp += b.params;
    tf += b.gflops;
  }
  std::snprintf(line, sizeof line, "%-22s %14lld %12.3f\n", "total", (long long)tp, tf);
  os << line;
  return os.str();
}

FrameBatch synthetic_batch(const OccupancyModel& model, const ModelContext& ctx, const std::vector<CameraModel>& cams,
                           const std::vector<Transform>& T_ego_from_cam, int64_t B, int64_t num_points, uint64_t seed) {
  torch::Generator gen = at::detail::createCPUGenerator(seed);
  FrameBatch fb;
  auto [W, H] = model.image_size();
  const int64_t N = int64_t(cams.size());
  if (W > 0) fb.images = torch::randn({B, N, 3, H, W}, gen, torch::kFloat);
  fb.cameras = cams;
  fb.T_ego_from_cam = torch::zeros({B, N, 4, 4}, torch::kDouble);
  for (int64_t n = 0; n < N; ++n) {
    Eigen::Matrix4d m = T_ego_from_cam[size_t(n)].matrix();
    torch::Tensor t = torch::from_blob(m.data(), {4, 4}, torch::kDouble).t().clone();  // Eigen is column-major
    for (int64_t b = 0; b < B; ++b) fb.T_ego_from_cam[b][n].copy_(t);
  }
  const GridSpec& g = ctx.grid;
  torch::Tensor lo = torch::tensor({g.min_m.x(), g.min_m.y(), g.min_m.z(), 0.0}, torch::kFloat);
  torch::Tensor hi = torch::tensor({g.max_m.x(), g.max_m.y(), g.max_m.z(), 1.0}, torch::kFloat);
  for (int64_t b = 0; b < B; ++b)
    fb.points.push_back(lo + (hi - lo) * torch::rand({num_points, 4}, gen, torch::kFloat));
  fb.T_world_from_ego = torch::eye(4, torch::kDouble).unsqueeze(0).repeat({B, 1, 1});
  fb.sequence_start = torch::ones({B}, torch::kBool);
  return fb;
}

torch::Tensor image_to_tensor(const cv::Mat& bgr, int64_t W, int64_t H) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("image_to_tensor: expected an 8-bit BGR image");
  cv::Mat rgb, resized;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (rgb.cols != W || rgb.rows != H) cv::resize(rgb, resized, cv::Size(int(W), int(H)), 0, 0, cv::INTER_AREA);
  else resized = rgb;
  torch::Tensor t = torch::from_blob(resized.data, {H, W, 3}, torch::kUInt8).to(torch::kFloat).div(255.0);
  torch::Tensor mean = torch::tensor({0.485f, 0.456f, 0.406f}), std = torch::tensor({0.229f, 0.224f, 0.225f});
  return ((t - mean) / std).permute({2, 0, 1}).contiguous();
}

torch::Tensor downsample_labels(const torch::Tensor& labels, int64_t s, int64_t free_id, int64_t ignore_id) {
  torch::Tensor y = labels.to(torch::kLong);
  if (s == 1) return y;
  const int64_t B = y.size(0), X = y.size(1) / s, Y = y.size(2) / s, Z = y.size(3) / s;
  TORCH_CHECK(X * s == y.size(1) && Y * s == y.size(2) && Z * s == y.size(3), "downsample_labels: grid not divisible");
  torch::Tensor ch = y.view({B, X, s, Y, s, Z, s}).permute({0, 1, 3, 5, 2, 4, 6}).reshape({B, X, Y, Z, s * s * s});
  const int64_t K = std::max<int64_t>(free_id, (ch.masked_fill(ch == ignore_id, 0)).max().item<int64_t>()) + 1;
  torch::Tensor best = torch::full({B, X, Y, Z}, -1, torch::kLong), best_n = torch::zeros({B, X, Y, Z}, torch::kLong);
  for (int64_t k = 0; k < K; ++k) {
    if (k == free_id || k == ignore_id) continue;
    torch::Tensor n = (ch == k).sum(-1);
    torch::Tensor better = n > best_n;  // strict: ties keep the lower id
    best = torch::where(better, torch::full_like(best, k), best);
    best_n = torch::where(better, n, best_n);
  }
  torch::Tensor any_free = (ch == free_id).any(-1);
  torch::Tensor out = torch::where(
      best >= 0, best, torch::where(any_free, torch::full_like(best, free_id), torch::full_like(best, ignore_id)));
  return out;
}

torch::Tensor upsample_logits(const torch::Tensor& logits, int64_t s) {
  if (s == 1) return logits;
  return logits.repeat_interleave(s, 2).repeat_interleave(s, 3).repeat_interleave(s, 4);
}

}  // namespace hocc::models
