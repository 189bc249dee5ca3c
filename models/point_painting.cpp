#include "models/point_painting.h"

#include <cmath>
#include <map>

#include "core/error.h"

namespace hocc::models {

namespace F = torch::nn::functional;

SweepVoxels sweep_voxels(const torch::Tensor& points, const torch::Tensor& labels, const GridSpec& g,
                         int64_t num_classes, int64_t free_id, int64_t ignore_id) {
  const torch::Tensor pts = points.to(torch::kFloat).contiguous();
  if (pts.dim() != 2 || pts.size(1) < 4)
    throw InputError("sweep_voxels: points must be [P, >= 4] (x, y, z, intensity)");
  const bool with_labels = labels.defined();
  if (with_labels && labels.numel() != pts.size(0)) throw InputError("sweep_voxels: one label per point is needed");
  const torch::Tensor lab = with_labels ? labels.to(torch::kLong).contiguous() : torch::Tensor();
  const int64_t X = g.dims.x(), Y = g.dims.y(), Z = g.dims.z();
  const double inv = 1.0 / g.voxel_m;
  struct Acc {
    double s[4] = {0, 0, 0, 0};
    int64_t n = 0;
    std::vector<int32_t> votes;
  };
  std::map<int64_t, Acc> acc;  // ordered: voxels come out in ascending flat index
  auto a = pts.accessor<float, 2>();
  const int64_t* l = with_labels ? lab.data_ptr<int64_t>() : nullptr;
  for (int64_t n = 0; n < pts.size(0); ++n) {
    const double fi = std::floor((double(a[n][0]) - g.min_m.x()) * inv);
    const double fj = std::floor((double(a[n][1]) - g.min_m.y()) * inv);
    const double fk = std::floor((double(a[n][2]) - g.min_m.z()) * inv);
    if (!(fi >= 0 && fj >= 0 && fk >= 0 && fi < X && fj < Y && fk < Z)) continue;
    Acc& v = acc[(int64_t(fi) * Y + int64_t(fj)) * Z + int64_t(fk)];
    for (int c = 0; c < 4; ++c) v.s[c] += a[n][c];
    ++v.n;
    if (l && l[n] != free_id && l[n] != ignore_id && l[n] >= 0 && l[n] < num_classes) {
      if (v.votes.empty()) v.votes.assign(size_t(num_classes), 0);
      ++v.votes[size_t(l[n])];
    }
  }
  const int64_t M = int64_t(acc.size());
  SweepVoxels out{torch::empty({M}, torch::kLong), torch::empty({M, 4}, torch::kFloat),
                  with_labels ? torch::full({M}, -1, torch::kLong) : torch::Tensor()};
  int64_t* idx = out.index.data_ptr<int64_t>();
  float* mean = out.mean.data_ptr<float>();
  int64_t* best = with_labels ? out.label.data_ptr<int64_t>() : nullptr;
  int64_t m = 0;
  for (const auto& [key, v] : acc) {
    idx[m] = key;
    for (int c = 0; c < 4; ++c) mean[m * 4 + c] = float(v.s[c] / double(v.n));
    if (best && !v.votes.empty()) {
      int64_t k = 0;
      for (int64_t c = 1; c < num_classes; ++c)
        if (v.votes[size_t(c)] > v.votes[size_t(k)]) k = c;
      best[m] = k;
    }
    ++m;
  }
  return out;
}

PointPainterImpl::PointPainterImpl(int64_t fpn_channels, int64_t num_classes, const PaintingConfig& cfg) {
  const int64_t L = cfg.local_channels;
  local1_ = register_module("local1", torch::nn::Conv2d(torch::nn::Conv2dOptions(3, L, 3).padding(1)));
  local2_ = register_module("local2", torch::nn::Conv2d(torch::nn::Conv2dOptions(L, L, 3).padding(1)));
  // Inputs: image RGB (3), local features (L), FPN features (C), height, intensity, seen fraction.
  fc1_ = register_module("fc1", torch::nn::Linear(3 + L + fpn_channels + 3, cfg.hidden));
  fc2_ = register_module("fc2", torch::nn::Linear(cfg.hidden, num_classes));
}

std::vector<torch::Tensor> PointPainterImpl::forward(const torch::Tensor& images, const torch::Tensor& feats,
                                                     const std::vector<SweepVoxels>& voxels,
                                                     const torch::Tensor& lidar_aug,
                                                     const std::vector<CameraModel>& cams,
                                                     const torch::Tensor& T_ego_from_cam, const torch::Tensor& img_aug,
                                                     int64_t W_in, int64_t H_in, ProjectionMode mode) {
  const int64_t B = int64_t(voxels.size()), N = int64_t(cams.size());
  TORCH_CHECK(images.size(0) == B * N && feats.size(0) == B * N, "PointPainter: images / feats must be [B * N, ...]");
  const torch::Tensor local = torch::relu(local2_->forward(torch::relu(local1_->forward(images))));
  const auto opt = F::GridSampleFuncOptions().mode(torch::kBilinear).align_corners(false);
  std::vector<torch::Tensor> out;
  for (int64_t b = 0; b < B; ++b) {
    const SweepVoxels& v = voxels[size_t(b)];
    if (v.index.numel() == 0) {  // nothing to paint: an empty score table that keeps the graph
      out.push_back(
          fc2_->forward(torch::relu(fc1_->forward(torch::zeros({0, fc1_->options.in_features()}, images.options())))));
      continue;
    }
    torch::Tensor xyz = v.mean.slice(1, 0, 3).to(torch::kDouble);
    if (lidar_aug.defined()) {
      const torch::Tensor inv = torch::linalg::inv(lidar_aug[b].to(torch::kDouble));
      xyz = torch::matmul(xyz, inv.slice(0, 0, 3).slice(1, 0, 3).t()) + inv.slice(0, 0, 3).select(1, 3);
    }
    const torch::Tensor aug = img_aug.defined() ? img_aug.slice(0, b, b + 1) : torch::Tensor();
    const CameraProjection pr =
        project_to_cameras(xyz.unsqueeze(0), cams, T_ego_from_cam.slice(0, b, b + 1), aug, W_in, H_in, mode);
    // grid_sample(align_corners = false) takes 2 loc - 1; [N, M, 1, 2] -> [N, C, M, 1] -> [N, M, C].
    const torch::Tensor grid = (pr.loc[0] * 2.0 - 1.0).to(images.scalar_type()).unsqueeze(2);
    auto sample = [&](const torch::Tensor& f) {
      return F::grid_sample(f.slice(0, b * N, (b + 1) * N), grid, opt).squeeze(3).permute({0, 2, 1});
    };
    const torch::Tensor s = torch::cat({sample(images), sample(local), sample(feats)}, 2);  // [N, M, C']
    const torch::Tensor w = pr.valid[0].to(s.scalar_type()).unsqueeze(2);                   // [N, M, 1]
    const torch::Tensor seen = w.sum(0);                                                    // [M, 1]
    const torch::Tensor f = (s * w).sum(0) / seen.clamp_min(1.0);
    // Height and intensity of the voxel's points (augmented frame: the grid's frame).
    const torch::Tensor extra = torch::cat({v.mean.slice(1, 2, 4), seen / double(N)}, 1).to(s.scalar_type());
    out.push_back(fc2_->forward(torch::relu(fc1_->forward(torch::cat({f, extra}, 1)))));
  }
  return out;
}

torch::Tensor add_voxel_scores(const torch::Tensor& logits, const std::vector<SweepVoxels>& voxels,
                               const std::vector<torch::Tensor>& scores) {
  const int64_t B = logits.size(0), K = logits.size(1);
  TORCH_CHECK(int64_t(voxels.size()) == B && int64_t(scores.size()) == B, "add_voxel_scores: one sweep per sample");
  std::vector<torch::Tensor> rows;
  for (int64_t b = 0; b < B; ++b) {
    const torch::Tensor flat = logits[b].reshape({K, -1});
    rows.push_back(torch::index_add(flat, 1, voxels[size_t(b)].index, scores[size_t(b)].t().to(flat.scalar_type())));
  }
  return torch::stack(rows).view(logits.sizes());
}

torch::Tensor voxel_score_loss(const std::vector<SweepVoxels>& voxels, const std::vector<torch::Tensor>& scores) {
  std::vector<torch::Tensor> rows, ys;
  for (size_t b = 0; b < voxels.size(); ++b) {
    if (!voxels[b].label.defined()) continue;
    const torch::Tensor keep = voxels[b].label >= 0;
    rows.push_back(scores[b].index({keep}));
    ys.push_back(voxels[b].label.index({keep}));
  }
  torch::Tensor r = rows.empty() ? torch::Tensor() : torch::cat(rows);
  if (!r.defined() || r.size(0) == 0) {
    torch::Tensor z;
    for (const auto& s : scores) z = z.defined() ? z + s.sum() * 0.0 : s.sum() * 0.0;
    return z.defined() ? z : torch::zeros({});
  }
  return F::cross_entropy(r, torch::cat(ys));
}

}  // namespace hocc::models
