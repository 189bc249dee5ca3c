#include "models/depth_supervision.h"

#include <algorithm>
#include <limits>

namespace hocc::models {

torch::Tensor lidar_depth_bins(const std::vector<torch::Tensor>& points, const torch::Tensor& lidar_aug,
                               const std::vector<CameraModel>& cams, const torch::Tensor& T_ego_from_cam,
                               const torch::Tensor& img_aug, int64_t W_in, int64_t H_in, int64_t fW, int64_t fH,
                               const DepthBins& bins, ProjectionMode mode) {
  torch::NoGradGuard ng;
  const int64_t B = int64_t(points.size()), N = int64_t(cams.size()), cells = fH * fW;
  TORCH_CHECK(T_ego_from_cam.size(0) == B, "lidar_depth_bins: one T_ego_from_cam per sample");
  const double inf = std::numeric_limits<double>::infinity();
  torch::Tensor nearest = torch::full({B * N * cells}, inf, torch::kDouble);
  for (int64_t b = 0; b < B; ++b) {
    const torch::Tensor& p = points[size_t(b)];
    if (p.size(0) == 0) continue;
    torch::Tensor xyz = p.slice(1, 0, 3).to(torch::kDouble);
    if (lidar_aug.defined()) {
      const torch::Tensor inv = torch::linalg::inv(lidar_aug[b].to(torch::kDouble));
      xyz = torch::matmul(xyz, inv.slice(0, 0, 3).slice(1, 0, 3).t()) + inv.slice(0, 0, 3).select(1, 3);
    }
    const torch::Tensor Tb = T_ego_from_cam.slice(0, b, b + 1).to(torch::kDouble);
    const torch::Tensor aug = img_aug.defined() ? img_aug.slice(0, b, b + 1) : torch::Tensor();
    const CameraProjection pr = project_to_cameras(xyz.unsqueeze(0), cams, Tb, aug, W_in, H_in, mode);
    for (int64_t n = 0; n < N; ++n) {
      const torch::Tensor v = pr.valid[0][n];
      if (!v.any().item<bool>()) continue;
      const torch::Tensor uv = pr.uv[0][n].index({v});  // [M, 2] input pixels
      const torch::Tensor dist = (xyz.index({v}) - Tb[0][n].slice(0, 0, 3).select(1, 3)).norm(2, 1);
      // Nearest frustum sample: u_j = j (W_in - 1) / (fW - 1).
      const double sx = fW > 1 ? double(fW - 1) / double(W_in - 1) : 0.0;
      const double sy = fH > 1 ? double(fH - 1) / double(H_in - 1) : 0.0;
      const torch::Tensor j = torch::round(uv.select(1, 0) * sx).clamp(0, fW - 1).to(torch::kLong);
      const torch::Tensor i = torch::round(uv.select(1, 1) * sy).clamp(0, fH - 1).to(torch::kLong);
      const torch::Tensor cell = ((b * N + n) * cells + i * fW + j).contiguous();
      const torch::Tensor dc = dist.contiguous();
      // A plain loop: a minimum is order-independent, so this repeats bit for bit (torch's
      // scatter_reduce does the same but warns that it is a beta API on every first call).
      const int64_t* c = cell.data_ptr<int64_t>();
      const double* d = dc.data_ptr<double>();
      double* best = nearest.data_ptr<double>();
      for (int64_t m = 0; m < cell.numel(); ++m) best[c[m]] = std::min(best[c[m]], d[m]);
    }
  }
  const torch::Tensor k = torch::round((nearest - bins.min_m) / bins.step_m);
  const torch::Tensor in = torch::isfinite(nearest) & (k >= 0) & (k < double(bins.bins));
  return torch::where(in, k + 1.0, torch::zeros_like(k)).to(torch::kLong).view({B * N, fH, fW});
}

torch::Tensor occupancy_depth_bins(const torch::Tensor& labels, const GridSpec& grid, int64_t free_id,
                                   int64_t ignore_id, const torch::Tensor& points_ego, const torch::Tensor& valid,
                                   int64_t fW, int64_t fH, const DepthBins& bins, double sample_m) {
  torch::NoGradGuard ng;
  const int64_t B = points_ego.size(0), N = points_ego.size(1), P = points_ego.size(3);
  TORCH_CHECK(points_ego.size(2) >= 2 && P == fH * fW && labels.dim() == 4 && labels.size(0) == B,
              "occupancy_depth_bins: points_ego [B, N, D >= 2, fH * fW, 3], labels [B, X, Y, Z]");
  const int64_t X = grid.dims.x(), Y = grid.dims.y(), Z = grid.dims.z();
  TORCH_CHECK(labels.size(1) == X && labels.size(2) == Y && labels.size(3) == Z,
              "occupancy_depth_bins: labels do not match the grid");
  // Each cell's ray from its first two bin points: origin and unit direction per metre of distance.
  const torch::Tensor p0 = points_ego.select(2, 0), p1 = points_ego.select(2, 1);  // [B, N, P, 3]
  const torch::Tensor dir = (p1 - p0) / bins.step_m;
  const torch::Tensor origin = p0 - bins.min_m * dir;
  // The distances that round to a bin, as in lidar_depth_bins: [min - step / 2, min + (D - 1/2) step).
  const double from_m = std::max(0.0, bins.min_m - 0.5 * bins.step_m);
  const double to_m = bins.min_m + (double(bins.bins) - 0.5) * bins.step_m;
  const torch::Tensor t = torch::arange(from_m, to_m, sample_m, torch::kDouble);  // [S]
  const int64_t S = t.size(0);
  torch::Tensor result = torch::zeros({B, N, P}, torch::kLong);
  const torch::Tensor lo = torch::tensor({grid.min_m.x(), grid.min_m.y(), grid.min_m.z()}, torch::kDouble);
  const torch::Tensor dims = torch::tensor({X, Y, Z}, torch::kLong);
  for (int64_t b = 0; b < B; ++b) {
    // [N, P, S, 3] sample points -> voxel indices; one sample at a time along the ray would be
    // slower than this whole-frame gather (6 x 720 x 280 samples at the small config).
    const torch::Tensor pts = origin[b].unsqueeze(2) + t.view({1, 1, S, 1}) * dir[b].unsqueeze(2);
    const torch::Tensor idx = torch::floor((pts - lo) / grid.voxel_m).to(torch::kLong);
    const torch::Tensor inside = ((idx >= 0) & (idx < dims)).all(-1);  // [N, P, S]
    const torch::Tensor ci = idx.clamp_min(0).minimum(dims - 1);
    const torch::Tensor flat = (ci.select(-1, 0) * Y + ci.select(-1, 1)) * Z + ci.select(-1, 2);
    const torch::Tensor lab = labels[b].flatten().to(torch::kLong).index({flat.flatten()}).view(flat.sizes());
    const torch::Tensor occupied = inside & (lab != free_id) & (lab != ignore_id);
    const torch::Tensor stop = occupied | (inside & (lab == ignore_id));
    // First stopping sample (argmax of the first true); none: no target.
    const torch::Tensor any = stop.any(-1);
    const torch::Tensor first = stop.to(torch::kByte).argmax(-1);  // [N, P]
    const torch::Tensor hit = any & occupied.gather(-1, first.unsqueeze(-1)).squeeze(-1) & valid[b];
    const torch::Tensor k = torch::round((t.index({first}) - bins.min_m) / bins.step_m).clamp(0, bins.bins - 1);
    result[b] = torch::where(hit, k.to(torch::kLong) + 1, torch::zeros_like(first));
  }
  return result.view({B * N, fH, fW});
}

torch::Tensor depth_bce_loss(const torch::Tensor& depth_prob, const torch::Tensor& target) {
  const int64_t D = depth_prob.size(1);
  TORCH_CHECK(target.dim() == 3 && target.size(0) == depth_prob.size(0) && target.size(1) == depth_prob.size(2) &&
                  target.size(2) == depth_prob.size(3),
              "depth_bce_loss: target must be [B * N, fH, fW] like depth_prob's cells");
  const torch::Tensor fg = (target > 0).flatten();
  const int64_t count = fg.sum().item<int64_t>();
  if (count == 0) return depth_prob.sum() * 0.0;
  const torch::Tensor prob = depth_prob.permute({0, 2, 3, 1}).reshape({-1, D}).index({fg});  // [M, D]
  const torch::Tensor onehot =
      torch::nn::functional::one_hot(target.flatten().index({fg}) - 1, D).to(prob.scalar_type());
  // binary_cross_entropy clamps its logs at -100, so a probability of exactly 0 stays finite.
  return torch::binary_cross_entropy(prob, onehot, {}, at::Reduction::Sum) / double(count);
}

}  // namespace hocc::models
