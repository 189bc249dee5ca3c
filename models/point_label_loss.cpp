#include "models/point_label_loss.h"

#include "core/error.h"

namespace hocc::models {

namespace F = torch::nn::functional;

torch::Tensor labelled_point_subset(const torch::Tensor& labels, int64_t max_points, int64_t free_id,
                                    int64_t ignore_id) {
  const torch::Tensor l = labels.to(torch::kLong);
  torch::Tensor idx = torch::nonzero((l != ignore_id) & (l != free_id)).flatten();
  const int64_t n = idx.numel();
  if (max_points > 0 && n > max_points) {
    // Every (n / max_points)-th point: spread over the sweep (rings and azimuths), no RNG.
    idx = idx.index(
        {torch::floor(torch::arange(max_points, torch::kDouble) * (double(n) / double(max_points))).to(torch::kLong)});
  }
  return idx;
}

namespace {

// Mean cross-entropy of rows `f` [M, C] against `y` [M]; a zero that keeps the graph when M = 0.
torch::Tensor ce_or_zero(const torch::Tensor& f, const torch::Tensor& y, torch::nn::Linear& classifier) {
  if (f.size(0) == 0) return classifier->weight.sum() * 0.0;
  return F::cross_entropy(classifier->forward(f), y);
}

}  // namespace

torch::Tensor image_point_label_loss(const torch::Tensor& feats, torch::nn::Linear& classifier,
                                     const std::vector<torch::Tensor>& points, const std::vector<torch::Tensor>& labels,
                                     const torch::Tensor& lidar_aug, const std::vector<CameraModel>& cams,
                                     const torch::Tensor& T_ego_from_cam, const torch::Tensor& img_aug, int64_t W_in,
                                     int64_t H_in, ProjectionMode mode, int64_t max_points, int64_t free_id,
                                     int64_t ignore_id) {
  const int64_t B = int64_t(points.size()), N = int64_t(cams.size());
  TORCH_CHECK(int64_t(labels.size()) == B, "image_point_label_loss: one label tensor per sample is needed");
  TORCH_CHECK(feats.size(0) == B * N, "image_point_label_loss: feats must be [B * N, C, h, w]");
  std::vector<torch::Tensor> rows, ys;
  for (int64_t b = 0; b < B; ++b) {
    const torch::Tensor idx = labelled_point_subset(labels[size_t(b)], max_points, free_id, ignore_id);
    if (idx.numel() == 0) continue;
    torch::Tensor xyz = points[size_t(b)].index_select(0, idx).slice(1, 0, 3).to(torch::kDouble);
    if (lidar_aug.defined()) {
      const torch::Tensor inv = torch::linalg::inv(lidar_aug[b].to(torch::kDouble));
      xyz = torch::matmul(xyz, inv.slice(0, 0, 3).slice(1, 0, 3).t()) + inv.slice(0, 0, 3).select(1, 3);
    }
    xyz = xyz.unsqueeze(0);
    const torch::Tensor y = labels[size_t(b)].index_select(0, idx).to(torch::kLong);
    const torch::Tensor aug = img_aug.defined() ? img_aug.slice(0, b, b + 1) : torch::Tensor();
    const CameraProjection pr = project_to_cameras(xyz, cams, T_ego_from_cam.slice(0, b, b + 1), aug, W_in, H_in, mode);
    // grid_sample(align_corners = false) takes 2 loc - 1; [N, Q, 1, 2] -> [N, C, Q, 1].
    const torch::Tensor grid = (pr.loc[0] * 2.0 - 1.0).to(feats.scalar_type()).unsqueeze(2);
    const torch::Tensor s = F::grid_sample(feats.slice(0, b * N, (b + 1) * N), grid,
                                           F::GridSampleFuncOptions().mode(torch::kBilinear).align_corners(false))
                                .squeeze(3)
                                .permute({0, 2, 1});  // [N, Q, C]
    const torch::Tensor v = pr.valid[0];              // [N, Q]
    rows.push_back(s.index({v}));
    ys.push_back(y.unsqueeze(0).expand({N, y.size(0)}).index({v}));
  }
  if (rows.empty()) return classifier->weight.sum() * 0.0;
  return ce_or_zero(torch::cat(rows), torch::cat(ys), classifier);
}

torch::Tensor bev_point_label_loss(const torch::Tensor& bev, torch::nn::Linear& classifier,
                                   const std::vector<torch::Tensor>& points, const std::vector<torch::Tensor>& labels,
                                   const BevGrid& grid, int64_t max_points, int64_t free_id, int64_t ignore_id) {
  const int64_t B = int64_t(points.size());
  TORCH_CHECK(int64_t(labels.size()) == B && bev.size(0) == B, "bev_point_label_loss: one sample per BEV map");
  std::vector<torch::Tensor> rows, ys;
  for (int64_t b = 0; b < B; ++b) {
    const torch::Tensor idx = labelled_point_subset(labels[size_t(b)], max_points, free_id, ignore_id);
    if (idx.numel() == 0) continue;
    const torch::Tensor p = points[size_t(b)].index_select(0, idx);
    const torch::Tensor y = labels[size_t(b)].index_select(0, idx).to(torch::kLong);
    // Normalised positions: X is the map's H axis (grid y), Y its W axis (grid x).
    const torch::Tensor gx = (p.select(1, 1) - grid.y_min) / (grid.cell_m * double(grid.ny)) * 2.0 - 1.0;
    const torch::Tensor gy = (p.select(1, 0) - grid.x_min) / (grid.cell_m * double(grid.nx)) * 2.0 - 1.0;
    const torch::Tensor in = (gx > -1) & (gx < 1) & (gy > -1) & (gy < 1);
    const torch::Tensor g = torch::stack({gx, gy}, 1).index({in}).to(bev.scalar_type()).view({1, -1, 1, 2});
    const torch::Tensor s = F::grid_sample(bev.slice(0, b, b + 1), g,
                                           F::GridSampleFuncOptions().mode(torch::kBilinear).align_corners(false))
                                .squeeze(3)[0]
                                .t();  // [Q, C]
    rows.push_back(s);
    ys.push_back(y.index({in}));
  }
  if (rows.empty()) return classifier->weight.sum() * 0.0;
  return ce_or_zero(torch::cat(rows), torch::cat(ys), classifier);
}

}  // namespace hocc::models
