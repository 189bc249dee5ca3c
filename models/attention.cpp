#include "models/attention.h"

#include <algorithm>
#include <cmath>

#include "core/config.h"

namespace hocc::models {

namespace F = torch::nn::functional;
namespace nn = torch::nn;

namespace {

// Deformable DETR's initialisation (models.md 6) of the sampling offsets [.. M, L, A, P, 2] (A
// anchors of P points each): weights 0, the bias puts point k of every anchor at distance k + 1
// along one ray per head; attention weights and bias 0 (uniform); value / output projections
// xavier with zero bias.
void init_deformable(nn::Linear& offsets, nn::Linear& attn, nn::Linear& value_proj, nn::Linear& out_proj, int64_t M,
                     int64_t L, int64_t A, int64_t P) {
  torch::NoGradGuard ng;
  nn::init::zeros_(offsets->weight);
  torch::Tensor bias = torch::zeros({M, L, A, P, 2});
  for (int64_t h = 0; h < M; ++h) {
    const double th = 2 * M_PI * double(h) / double(M);
    const double cx = std::cos(th), cy = std::sin(th), mx = std::max(std::abs(cx), std::abs(cy));
    for (int64_t k = 0; k < P; ++k) {
      bias.select(0, h).select(2, k).select(2, 0).fill_(double(k + 1) * cx / mx);
      bias.select(0, h).select(2, k).select(2, 1).fill_(double(k + 1) * cy / mx);
    }
  }
  offsets->bias.copy_(bias.view(-1));
  nn::init::zeros_(attn->weight);
  nn::init::zeros_(attn->bias);
  for (auto* lin : {&value_proj, &out_proj}) {
    nn::init::xavier_uniform_((*lin)->weight);
    nn::init::zeros_((*lin)->bias);
  }
}

}  // namespace

torch::Tensor ms_deform_attn_core(const std::vector<torch::Tensor>& values, const torch::Tensor& loc,
                                  const torch::Tensor& weights) {
  const int64_t Bv = loc.size(0), Lq = loc.size(1), M = loc.size(2), L = loc.size(3), P = loc.size(4);
  TORCH_CHECK(int64_t(values.size()) == L, "ms_deform_attn_core: one value map per level");
  const int64_t D = values[0].size(2);
  // [Bv, Lq, M, L, P, 2] -> per level [Bv * M, Lq, P, 2]
  torch::Tensor grid = (2 * loc - 1).permute({0, 2, 3, 1, 4, 5});                      // [Bv, M, L, Lq, P, 2]
  torch::Tensor w = weights.permute({0, 2, 1, 3, 4}).reshape({Bv * M, 1, Lq, L * P});  // level-major last dim
  std::vector<torch::Tensor> sampled;
  for (int64_t l = 0; l < L; ++l) {
    torch::Tensor v = values[size_t(l)].reshape({Bv * M, D, values[size_t(l)].size(3), values[size_t(l)].size(4)});
    torch::Tensor g = grid.select(2, l).reshape({Bv * M, Lq, P, 2});
    sampled.push_back(F::grid_sample(
        v, g, F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(false)));
  }
  torch::Tensor s = torch::cat(sampled, 3);                       // [Bv*M, D, Lq, L*P]
  torch::Tensor out = (s * w).sum(3);                             // [Bv*M, D, Lq]
  return out.view({Bv, M * D, Lq}).transpose(1, 2).contiguous();  // [Bv, Lq, M*D]
}

CrossAttnConfig CrossAttnConfig::from_config(const ConfigNode& node) {
  CrossAttnConfig c;
  c.channels = get_int_in(node, "channels", c.channels, 1, 4096);
  c.heads = get_int_in(node, "heads", c.heads, 1, 64);
  c.levels = get_int_in(node, "levels", c.levels, 1, 8);
  c.points_per_anchor = get_int_in(node, "points_per_anchor", c.points_per_anchor, 1, 32);
  if (node.has("z_anchors_m")) c.z_anchors_m = get_double_list(node, "z_anchors_m");
  if (c.z_anchors_m.empty()) node.fail_key("z_anchors_m", "at least one anchor height is needed");
  c.dropout = node.get<double>("dropout", c.dropout);
  if (c.dropout < 0 || c.dropout >= 1) node.fail_key("dropout", "expected a probability in [0, 1)");
  if (c.channels % c.heads != 0) node.fail_key("heads", "channels must be divisible by heads");
  node.finish();
  return c;
}

SpatialCrossAttentionImpl::SpatialCrossAttentionImpl(const CrossAttnConfig& c, int64_t cin) : cfg(c) {
  const int64_t C = cfg.channels, M = cfg.heads, L = cfg.levels, A = int64_t(cfg.z_anchors_m.size()),
                P = cfg.points_per_anchor;
  value_conv = register_module("value_conv", nn::Conv2d(nn::Conv2dOptions(cin, C, 1)));
  value_proj = register_module("value_proj", nn::Linear(C, C));
  offsets = register_module("offsets", nn::Linear(C, M * L * A * P * 2));
  attn = register_module("attn", nn::Linear(C, M * L * A * P));
  out_proj = register_module("out_proj", nn::Linear(C, C));
  drop = register_module("drop", nn::Dropout(cfg.dropout));
  init_deformable(offsets, attn, value_proj, out_proj, M, L, A, P);
  torch::NoGradGuard ng;
  nn::init::xavier_uniform_(value_conv->weight);
  nn::init::zeros_(value_conv->bias);
}

torch::Tensor SpatialCrossAttentionImpl::anchors(const BevGrid& grid) const {
  torch::Tensor c = grid.cell_centers();  // [XY, 2]
  const int64_t A = int64_t(cfg.z_anchors_m.size());
  torch::Tensor z = torch::tensor(cfg.z_anchors_m, torch::kDouble);
  torch::Tensor xy = c.unsqueeze(1).expand({c.size(0), A, 2});
  return torch::cat({xy, z.view({1, A, 1}).expand({c.size(0), A, 1})}, 2).reshape({-1, 3});
}

torch::Tensor SpatialCrossAttentionImpl::forward(const torch::Tensor& query,
                                                 const std::vector<torch::Tensor>& cam_feats,
                                                 const CameraProjection& proj, int64_t N,
                                                 const torch::Tensor& anchor_weight) {
  const int64_t B = query.size(0), C = query.size(1), X = query.size(2), Y = query.size(3);
  const int64_t Lq = X * Y, M = cfg.heads, L = cfg.levels, A = int64_t(cfg.z_anchors_m.size()),
                P = cfg.points_per_anchor, D = C / M;
  TORCH_CHECK(int64_t(cam_feats.size()) >= L, "cross-attention needs ", L, " camera feature levels");
  torch::Tensor q = query.flatten(2).transpose(1, 2);  // [B, Lq, C]

  // Values: shared 1x1 conv then the value projection, per level -> [B*N, M, D, H, W].
  std::vector<torch::Tensor> values;
  for (int64_t l = 0; l < L; ++l) {
    torch::Tensor v = counted(value_conv, cam_feats[size_t(l)]);
    const int64_t H = v.size(2), W = v.size(3);
    v = counted(value_proj, v.flatten(2).transpose(1, 2));  // [B*N, HW, C]
    values.push_back(v.transpose(1, 2).reshape({B * N, M, D, H, W}));
  }

  torch::Tensor valid = proj.valid.view({B, N, Lq, A});
  torch::Tensor loc = proj.loc.view({B, N, Lq, A, 2});
  torch::Tensor seen = valid.any(3);  // [B, N, Lq]

  // Re-batch: for each (sample, camera) the queries it sees, padded to the longest list.
  std::vector<torch::Tensor> idx(size_t(B * N));
  int64_t max_len = 1;
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n) {
      idx[size_t(b * N + n)] = seen[b][n].nonzero().view(-1);
      max_len = std::max(max_len, idx[size_t(b * N + n)].size(0));
    }
  torch::Tensor gather = torch::zeros({B * N, max_len}, torch::kLong);
  torch::Tensor used = torch::zeros({B * N, max_len}, torch::kBool);
  for (int64_t i = 0; i < B * N; ++i) {
    const int64_t n = idx[size_t(i)].size(0);
    gather[i].slice(0, 0, n).copy_(idx[size_t(i)]);
    used[i].slice(0, 0, n).fill_(true);
  }
  torch::Tensor bsel = torch::arange(B * N).div(N, "floor").view({B * N, 1}).expand({B * N, max_len});
  torch::Tensor qs = q.index({bsel, gather});  // [BN, ml, C]
  torch::Tensor ref =
      loc.view({B * N, Lq, A, 2})
          .gather(1, gather.view({B * N, max_len, 1, 1}).expand({B * N, max_len, A, 2}));  // [BN, ml, A, 2]
  torch::Tensor vref =
      valid.view({B * N, Lq, A}).gather(1, gather.view({B * N, max_len, 1}).expand({B * N, max_len, A}));

  // Offsets are in feature pixels of each level (divided by (W_l, H_l)); anchor a's points sit
  // around anchor a's projection.
  torch::Tensor off = counted(offsets, qs).view({B * N, max_len, M, L, A, P, 2});
  std::vector<torch::Tensor> wh;
  for (int64_t l = 0; l < L; ++l)
    wh.push_back(torch::tensor({float(values[size_t(l)].size(4)), float(values[size_t(l)].size(3))}));
  torch::Tensor norm = torch::stack(wh, 0).view({1, 1, 1, L, 1, 1, 2});
  torch::Tensor sample = ref.view({B * N, max_len, 1, 1, A, 1, 2}) + off / norm;
  torch::Tensor logits = counted(attn, qs).view({B * N, max_len, M, L, A, P});
  // Invalid anchors (behind / outside this camera) get no weight; each query here has one valid.
  logits = logits.masked_fill(~vref.view({B * N, max_len, 1, 1, A, 1}), -1e9);
  torch::Tensor w = torch::softmax(logits.view({B * N, max_len, M, L * A * P}), 3).view({B * N, max_len, M, L, A, P});
  if (anchor_weight.defined()) {
    TORCH_CHECK(anchor_weight.numel() == B * N * Lq * A, "cross-attention: anchor_weight must be [B, N, X * Y * A]");
    torch::Tensor aw = anchor_weight.to(w.scalar_type())
                           .reshape({B * N, Lq, A})
                           .gather(1, gather.view({B * N, max_len, 1}).expand({B * N, max_len, A}));
    w = w * aw.view({B * N, max_len, 1, 1, A, 1});
  }
  w = w.view({B * N, max_len, M, L, A * P});
  torch::Tensor out = ms_deform_attn_core(values, sample.view({B * N, max_len, M, L, A * P, 2}), w);  // [BN, ml, C]
  out = out * used.unsqueeze(2).to(out.scalar_type());

  // Sum back per sample over cameras, divide by the number of cameras that see the query.
  torch::Tensor flat_idx = (bsel * Lq + gather).view(-1);
  torch::Tensor acc = torch::zeros({B * Lq, C}, out.options()).index_add(0, flat_idx, out.view({-1, C}));
  torch::Tensor count = seen.sum(1).view({B * Lq, 1}).to(out.scalar_type());
  acc = acc / count.clamp_min(1);
  torch::Tensor res = drop->forward(counted(out_proj, acc));
  // No camera sees the cell: 0 (out_proj's bias would otherwise leak in).
  res = res * (count > 0).to(res.scalar_type());
  return res.view({B, X, Y, C}).permute({0, 3, 1, 2}).contiguous();
}

BevSelfAttentionImpl::BevSelfAttentionImpl(int64_t C, int64_t M, int64_t P) : heads(M), points(P) {
  TORCH_CHECK(C % M == 0, "BevSelfAttention: channels must be divisible by heads");
  value_proj = register_module("value_proj", nn::Linear(C, C));
  offsets = register_module("offsets", nn::Linear(C, M * P * 2));
  attn = register_module("attn", nn::Linear(C, M * P));
  out_proj = register_module("out_proj", nn::Linear(C, C));
  init_deformable(offsets, attn, value_proj, out_proj, M, 1, 1, P);
}

torch::Tensor BevSelfAttentionImpl::forward(const torch::Tensor& query, const torch::Tensor& value) {
  const int64_t B = query.size(0), C = query.size(1), X = query.size(2), Y = query.size(3), Lq = X * Y;
  const int64_t M = heads, P = points;
  // The map as an image of X rows and Y columns: cell (i, j) at loc ((j + 0.5) / Y, (i + 0.5) / X).
  torch::Tensor q = query.flatten(2).transpose(1, 2);                       // [B, Lq, C]
  torch::Tensor v = counted(value_proj, value.flatten(2).transpose(1, 2));  // [B, Lq, C]
  v = v.transpose(1, 2).reshape({B, M, C / M, X, Y});
  auto g = torch::meshgrid(
      {(torch::arange(X, torch::kFloat) + 0.5) / double(X), (torch::arange(Y, torch::kFloat) + 0.5) / double(Y)}, "ij");
  torch::Tensor ref =
      torch::stack({g[1].reshape(-1), g[0].reshape(-1)}, 1).to(q.scalar_type());  // [Lq, 2] (x = col, y = row)
  torch::Tensor norm = torch::tensor({float(Y), float(X)}, q.options());
  torch::Tensor off = counted(offsets, q).view({B, Lq, M, 1, P, 2});
  torch::Tensor loc = ref.view({1, Lq, 1, 1, 1, 2}) + off / norm;
  torch::Tensor w = torch::softmax(counted(attn, q).view({B, Lq, M, P}), 3).view({B, Lq, M, 1, P});
  torch::Tensor out = counted(out_proj, ms_deform_attn_core({v}, loc, w));  // [B, Lq, C]
  return out.transpose(1, 2).reshape({B, C, X, Y});
}

BevPositionImpl::BevPositionImpl(int64_t channels, int64_t nx, int64_t ny) {
  row = register_parameter("row", torch::rand({channels / 2, nx, 1}));
  col = register_parameter("col", torch::rand({channels - channels / 2, 1, ny}));
}

torch::Tensor BevPositionImpl::forward() const {
  return torch::cat(
             {row.expand({row.size(0), row.size(1), col.size(2)}), col.expand({col.size(0), row.size(1), col.size(2)})},
             0)
      .unsqueeze(0);
}

}  // namespace hocc::models
