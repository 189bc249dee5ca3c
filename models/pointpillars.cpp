#include "models/pointpillars.h"

#include <cmath>

#include "core/config.h"
#include "core/error.h"

namespace hocc::models {

namespace nn = torch::nn;

Pillars voxelize(const std::vector<torch::Tensor>& points, const PillarGrid& g) {
  const int64_t M = g.max_points;
  std::vector<float> vox;  // grows by M * 4 per pillar
  std::vector<int64_t> num, coords;
  std::vector<int32_t> pillar_of(size_t(g.nx * g.ny));
  for (size_t b = 0; b < points.size(); ++b) {
    torch::Tensor pts = points[b].to(torch::kFloat).contiguous();
    if (pts.dim() != 2 || pts.size(1) < 4)
      throw InputError("voxelize: points of sample " + std::to_string(b) + " must be [P, >=4] (x, y, z, intensity)");
    std::fill(pillar_of.begin(), pillar_of.end(), -1);
    const int64_t base = int64_t(num.size());
    int64_t kept = 0;
    auto a = pts.accessor<float, 2>();
    // One pass in input order gives mmcv's "first points, first pillars" semantics exactly.
    for (int64_t i = 0; i < pts.size(0); ++i) {
      const float x = a[i][0], y = a[i][1], z = a[i][2];
      if (!(x >= g.x_min && x < g.x_max && y >= g.y_min && y < g.y_max && z >= g.z_min && z < g.z_max)) continue;
      const int64_t ix = std::min<int64_t>(int64_t(std::floor((x - g.x_min) / g.pillar_m)), g.nx - 1);
      const int64_t iy = std::min<int64_t>(int64_t(std::floor((y - g.y_min) / g.pillar_m)), g.ny - 1);
      int32_t& p = pillar_of[size_t(ix * g.ny + iy)];
      if (p < 0) {
        if (kept >= g.max_pillars) continue;
        p = int32_t(base + kept++);
        num.push_back(0);
        coords.insert(coords.end(), {int64_t(b), ix, iy});
        vox.resize(vox.size() + size_t(M * 4), 0.f);
      }
      int64_t& n = num[size_t(p)];
      if (n >= M) continue;
      float* dst = vox.data() + (size_t(p) * M + size_t(n)) * 4;
      for (int c = 0; c < 4; ++c) dst[c] = a[i][c];
      ++n;
    }
  }
  Pillars out;
  const int64_t P = int64_t(num.size());
  out.points = torch::from_blob(vox.data(), {P, M, 4}, torch::kFloat).clone();
  out.num_points = torch::from_blob(num.data(), {P}, torch::kLong).clone();
  out.coords = torch::from_blob(coords.data(), {P, 3}, torch::kLong).clone();
  return out;
}

torch::Tensor lidar_occupancy(const std::vector<torch::Tensor>& points, const GridSpec& g, bool with_intensity) {
  const int64_t B = int64_t(points.size()), X = g.dims.x(), Y = g.dims.y(), Z = g.dims.z();
  const int64_t C = with_intensity ? 2 : 1, V = Z * X * Y;
  torch::Tensor occ = torch::zeros({B, C, Z, X, Y}, torch::kFloat);
  float* o = occ.data_ptr<float>();
  std::vector<float> count;
  const double inv = 1.0 / g.voxel_m;
  for (int64_t b = 0; b < B; ++b) {
    torch::Tensor pts = points[size_t(b)].to(torch::kFloat).contiguous();
    if (pts.dim() != 2 || pts.size(1) < 4)
      throw InputError("lidar_occupancy: points of sample " + std::to_string(b) +
                       " must be [P, >=4] (x, y, z, intensity)");
    auto a = pts.accessor<float, 2>();
    float* ob = o + b * C * V;
    if (with_intensity) count.assign(size_t(V), 0.f);
    for (int64_t n = 0; n < pts.size(0); ++n) {
      const double fi = std::floor((double(a[n][0]) - g.min_m.x()) * inv);
      const double fj = std::floor((double(a[n][1]) - g.min_m.y()) * inv);
      const double fk = std::floor((double(a[n][2]) - g.min_m.z()) * inv);
      if (!(fi >= 0 && fj >= 0 && fk >= 0 && fi < X && fj < Y && fk < Z)) continue;
      const int64_t v = (int64_t(fk) * X + int64_t(fi)) * Y + int64_t(fj);
      ob[v] = 1.f;
      if (with_intensity) {
        ob[V + v] += a[n][3];
        count[size_t(v)] += 1.f;
      }
    }
    if (with_intensity)
      for (int64_t v = 0; v < V; ++v)
        if (count[size_t(v)] > 0) ob[V + v] /= count[size_t(v)];
  }
  return occ;
}

torch::Tensor decorate(const Pillars& p, const PillarGrid& g) {
  const int64_t M = p.points.size(1);
  torch::Tensor xyz = p.points.slice(2, 0, 3);
  torch::Tensor n = p.num_points.to(torch::kFloat).clamp_min(1).view({-1, 1, 1});
  torch::Tensor mean = xyz.sum(1, true) / n;  // padded rows are zero, so the sum is exact
  torch::Tensor f_cluster = xyz - mean;
  torch::Tensor cx = (p.coords.select(1, 1).to(torch::kFloat) * g.pillar_m + g.pillar_m / 2 + g.x_min).view({-1, 1});
  torch::Tensor cy = (p.coords.select(1, 2).to(torch::kFloat) * g.pillar_m + g.pillar_m / 2 + g.y_min).view({-1, 1});
  // Non-legacy form: a new tensor, so the raw x, y stay intact (mmdet3d legacy=True overwrote them).
  torch::Tensor f_center = torch::stack({p.points.select(2, 0) - cx, p.points.select(2, 1) - cy}, 2);
  torch::Tensor feat = torch::cat({p.points, f_cluster, f_center}, 2);
  torch::Tensor mask = (torch::arange(M).view({1, M}) < p.num_points.view({-1, 1})).to(torch::kFloat).unsqueeze(2);
  return feat * mask;
}

PillarFeatureNetImpl::PillarFeatureNetImpl(int64_t out_channels) {
  linear = register_module("linear", nn::Linear(nn::LinearOptions(9, out_channels).bias(false)));
  bn = register_module("bn", nn::BatchNorm1d(nn::BatchNormOptions(out_channels).eps(1e-3).momentum(0.01)));
}

torch::Tensor PillarFeatureNetImpl::forward(const torch::Tensor& feats) {
  const int64_t P = feats.size(0), M = feats.size(1);
  torch::Tensor y = counted(linear, feats.reshape({P * M, 9}));
  // BN over the P*M rows; with zero pillars (an empty sweep) there is nothing to normalise.
  if (P > 0) y = bn->forward(y);
  y = torch::relu(y).view({P, M, y.size(1)});  // explicit C: -1 is ambiguous when P = 0
  if (P == 0) return y.sum(1);
  return std::get<0>(y.max(1));
}

torch::Tensor scatter_pillars(const torch::Tensor& feats, const torch::Tensor& coords, int64_t batch, int64_t nx,
                              int64_t ny) {
  const int64_t C = feats.size(1);
  // Channels-last canvas: each pillar writes one contiguous C-vector, then one permute.
  torch::Tensor canvas = torch::zeros({batch * nx * ny, C}, feats.options());
  torch::Tensor flat = (coords.select(1, 0) * nx + coords.select(1, 1)) * ny + coords.select(1, 2);
  canvas = canvas.index_copy(0, flat, feats);
  return canvas.view({batch, nx, ny, C}).permute({0, 3, 1, 2}).contiguous();
}

SecondConfig SecondConfig::from_config(const ConfigNode& node) {
  SecondConfig c;
  if (node.has("channels")) c.channels = get_int_list(node, "channels");
  if (node.has("layers")) c.layers = get_int_list(node, "layers");
  if (node.has("strides")) c.strides = get_int_list(node, "strides");
  if (node.has("up_strides")) c.up_strides = get_int_list(node, "up_strides");
  c.up_channels = get_int_in(node, "up_channels", c.up_channels, 1, 4096);
  const size_t L = c.channels.size();
  if (L == 0 || c.layers.size() != L || c.strides.size() != L || c.up_strides.size() != L)
    node.fail("channels, layers, strides and up_strides need the same (non-zero) number of entries");
  int64_t total = 1;
  for (size_t l = 0; l < L; ++l) {
    total *= c.strides[l];
    if (c.up_strides[l] != total)
      node.fail_key("up_strides",
                    "each level's up-stride must equal its total stride (output at the input resolution)");
  }
  node.finish();
  return c;
}

SecondImpl::SecondImpl(int64_t in, const SecondConfig& c) : cfg(c) {
  for (size_t l = 0; l < cfg.channels.size(); ++l) {
    nn::Sequential seq;
    seq->push_back(ConvBNAct(in, cfg.channels[l], 3, cfg.strides[l], true, 1e-3, 0.01));
    for (int64_t k = 0; k < cfg.layers[l]; ++k)
      seq->push_back(ConvBNAct(cfg.channels[l], cfg.channels[l], 3, 1, true, 1e-3, 0.01));
    stages.push_back(register_module("stage" + std::to_string(l), seq));
    const int64_t s = cfg.up_strides[l];
    ups.push_back(register_module(
        "up" + std::to_string(l),
        nn::ConvTranspose2d(nn::ConvTranspose2dOptions(cfg.channels[l], cfg.up_channels, s).stride(s).bias(false))));
    up_bns.push_back(register_module("up_bn" + std::to_string(l),
                                     nn::BatchNorm2d(nn::BatchNormOptions(cfg.up_channels).eps(1e-3).momentum(0.01))));
    in = cfg.channels[l];
  }
}

torch::Tensor SecondImpl::forward(const torch::Tensor& x) {
  std::vector<torch::Tensor> outs;
  torch::Tensor y = x;
  for (size_t l = 0; l < stages.size(); ++l) {
    y = stages[l]->forward(y);
    outs.push_back(torch::relu(up_bns[l]->forward(counted(ups[l], y))));
  }
  return torch::cat(outs, 1);
}

}  // namespace hocc::models
