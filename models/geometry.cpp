#include "models/geometry.h"

#include <cmath>

#include "core/error.h"

namespace hocc::models {

ProjectionMode parse_projection_mode(const std::string& name, const std::string& where) {
  if (name == "distortion_aware") return ProjectionMode::kDistortionAware;
  if (name == "pinhole") return ProjectionMode::kPinhole;
  throw InputError(where_what(where, "expected distortion_aware | pinhole, got '" + name + "'"));
}

torch::Tensor resize_aug(const CameraModel& cam, int64_t W_in, int64_t H_in) {
  const double sx = double(W_in) / cam.width, sy = double(H_in) / cam.height;
  auto A = torch::eye(3, torch::kDouble);
  A[0][0] = sx;
  A[1][1] = sy;
  A[0][2] = 0.5 * sx - 0.5;
  A[1][2] = 0.5 * sy - 0.5;
  return A;
}

namespace {

// (x'', y'') of normalised pinhole coordinates (x, y), the formulas of core/camera.h.
std::pair<torch::Tensor, torch::Tensor> distort(const CameraModel& c, const torch::Tensor& x, const torch::Tensor& y,
                                                const torch::Tensor& theta) {
  const auto& d = c.dist;
  switch (c.type) {
    case CameraModel::Type::kPinhole: return {x, y};
    case CameraModel::Type::kRational: {
      torch::Tensor r2 = x * x + y * y;
      torch::Tensor r4 = r2 * r2, r6 = r4 * r2;
      torch::Tensor s = (1 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1 + d[5] * r2 + d[6] * r4 + d[7] * r6);
      torch::Tensor xd = x * s + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
      torch::Tensor yd = y * s + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
      return {xd, yd};
    }
    case CameraModel::Type::kKannalaBrandt: {
      torch::Tensor r = torch::sqrt(x * x + y * y);
      torch::Tensor t2 = theta * theta;
      torch::Tensor theta_d = theta * (1 + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
      // theta_d / r -> 1 on the optical axis (the limit core uses).
      torch::Tensor scale = torch::where(r > 1e-12, theta_d / r.clamp_min(1e-12), torch::ones_like(r));
      return {x * scale, y * scale};
    }
  }
  throw std::logic_error("unknown camera type");
}

}  // namespace

CameraProjection project_to_cameras(const torch::Tensor& points_ego, const std::vector<CameraModel>& cams,
                                    const torch::Tensor& T_ego_from_cam, const torch::Tensor& img_aug, int64_t W_in,
                                    int64_t H_in, ProjectionMode mode) {
  const int64_t B = points_ego.size(0), N = int64_t(cams.size());
  TORCH_CHECK(T_ego_from_cam.dim() == 4 && T_ego_from_cam.size(0) == B && T_ego_from_cam.size(1) == N,
              "T_ego_from_cam must be [B, N, 4, 4]");
  torch::Tensor P = points_ego.to(torch::kDouble);
  torch::Tensor T = T_ego_from_cam.to(torch::kDouble);
  std::vector<torch::Tensor> uvs, valids, depths;
  for (int64_t n = 0; n < N; ++n) {
    const CameraModel& c = cams[size_t(n)];
    torch::Tensor R = T.select(1, n).slice(1, 0, 3).slice(2, 0, 3);  // [B, 3, 3]
    torch::Tensor t = T.select(1, n).slice(1, 0, 3).select(2, 3);    // [B, 3]
    torch::Tensor Pc = torch::matmul(P - t.unsqueeze(1), R);         // rows: R^T (P - t)
    torch::Tensor X = Pc.select(2, 0), Y = Pc.select(2, 1), Z = Pc.select(2, 2);
    torch::Tensor rxy = torch::sqrt(X * X + Y * Y);
    torch::Tensor valid = Z > 1e-9 * torch::sqrt(X * X + Y * Y + Z * Z);
    // Keep invalid points finite so nothing downstream sees inf / NaN.
    torch::Tensor Zs = torch::where(valid, Z, torch::ones_like(Z));
    torch::Tensor x = X / Zs, y = Y / Zs;
    torch::Tensor xd = x, yd = y;
    if (mode == ProjectionMode::kDistortionAware) {
      // Beyond max_theta_rad the distortion polynomial may fold back into the image: reject.
      torch::Tensor theta = torch::atan2(rxy, Z);
      valid = valid & (theta <= c.max_theta_rad);
      std::tie(xd, yd) = distort(c, x, y, theta);
    }
    torch::Tensor u = c.fx * xd + c.cx, v = c.fy * yd + c.cy;
    torch::Tensor A = img_aug.defined() ? img_aug.to(torch::kDouble).select(1, n)
                                        : resize_aug(c, W_in, H_in).unsqueeze(0).expand({B, 3, 3});
    auto a = [&](int i, int j) { return A.select(1, i).select(1, j).unsqueeze(1); };  // [B, 1]
    torch::Tensor ua = a(0, 0) * u + a(0, 1) * v + a(0, 2);
    torch::Tensor va = a(1, 0) * u + a(1, 1) * v + a(1, 2);
    torch::Tensor wa = a(2, 0) * u + a(2, 1) * v + a(2, 2);
    ua = ua / wa;
    va = va / wa;
    valid = valid & torch::isfinite(ua) & torch::isfinite(va) & (ua > -0.5) & (ua < W_in - 0.5) & (va > -0.5) &
            (va < H_in - 0.5);
    uvs.push_back(torch::stack({ua, va}, 2));
    valids.push_back(valid);
    depths.push_back(Z);
  }
  CameraProjection out;
  out.uv = torch::stack(uvs, 1);
  out.valid = torch::stack(valids, 1);
  out.depth = torch::stack(depths, 1);
  torch::Tensor wh = torch::tensor({double(W_in), double(H_in)}, torch::kDouble);
  torch::Tensor loc = (out.uv + 0.5) / wh;
  out.loc = torch::where(out.valid.unsqueeze(3), loc, torch::full_like(loc, -1.0)).to(torch::kFloat);
  return out;
}

torch::Tensor unaugment_points(const torch::Tensor& points_aug, const torch::Tensor& lidar_aug) {
  if (!lidar_aug.defined()) return points_aug;
  torch::Tensor inv = torch::linalg::inv(lidar_aug.to(torch::kDouble));
  return torch::matmul(points_aug.to(torch::kDouble), inv.slice(1, 0, 3).slice(2, 0, 3).transpose(1, 2)) +
         inv.slice(1, 0, 3).select(2, 3).unsqueeze(1);
}

torch::Tensor BevGrid::cell_centers() const {
  torch::Tensor xs = x_min + (torch::arange(nx, torch::kDouble) + 0.5) * cell_m;
  torch::Tensor ys = y_min + (torch::arange(ny, torch::kDouble) + 0.5) * cell_m;
  auto g = torch::meshgrid({xs, ys}, "ij");
  return torch::stack({g[0].reshape(-1), g[1].reshape(-1)}, 1);
}

torch::Tensor warp_bev(const torch::Tensor& feat_prev, const torch::Tensor& T_prev_from_cur, const BevGrid& g) {
  const int64_t B = feat_prev.size(0);
  TORCH_CHECK(feat_prev.size(2) == g.nx && feat_prev.size(3) == g.ny, "warp_bev: feature size differs from the grid");
  torch::Tensor c = g.cell_centers();  // [XY, 2]
  torch::Tensor p =
      torch::cat({c, torch::zeros({c.size(0), 1}, torch::kDouble), torch::ones({c.size(0), 1}, torch::kDouble)}, 1);
  torch::Tensor q = torch::matmul(T_prev_from_cur.to(torch::kDouble), p.t().unsqueeze(0).expand({B, 4, c.size(0)}));
  // [B, C, X, Y]: grid_sample's width axis is y (last dim), its height axis is x.
  torch::Tensor gx = 2 * (q.select(1, 1) - g.y_min) / (g.ny * g.cell_m) - 1;
  torch::Tensor gy = 2 * (q.select(1, 0) - g.x_min) / (g.nx * g.cell_m) - 1;
  torch::Tensor grid = torch::stack({gx, gy}, 2).view({B, g.nx, g.ny, 2}).to(feat_prev.scalar_type());
  namespace F = torch::nn::functional;
  return F::grid_sample(
      feat_prev, grid,
      F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kZeros).align_corners(false));
}

torch::Tensor HistoryQueue::fuse(const torch::Tensor& feat, const torch::Tensor& T_world_from_ego,
                                 const torch::Tensor& sequence_start) {
  if (num_past_ == 0) return feat;
  const int64_t B = feat.size(0);
  torch::Tensor pose = T_world_from_ego.to(torch::kDouble);
  torch::Tensor cur = feat.detach();
  bool fresh = !enabled_ || feats_.empty() || !feats_[0].sizes().equals(feat.sizes());
  if (fresh) {
    feats_.assign(size_t(num_past_), cur);
    poses_.assign(size_t(num_past_), pose);
  } else if (sequence_start.defined() && sequence_start.any().item<bool>()) {
    torch::Tensor s = sequence_start.to(torch::kBool).view({B, 1, 1, 1});
    torch::Tensor s2 = sequence_start.to(torch::kBool).view({B, 1, 1});
    for (size_t k = 0; k < feats_.size(); ++k) {
      feats_[k] = torch::where(s, cur, feats_[k]);
      poses_[k] = torch::where(s2, pose, poses_[k]);
    }
  }
  std::vector<torch::Tensor> parts{feat};
  for (size_t k = 0; k < feats_.size(); ++k) {
    torch::Tensor T_prev_from_cur = torch::matmul(torch::linalg::inv(poses_[k]), pose);
    parts.push_back(warp_bev(feats_[k], T_prev_from_cur, grid_));
  }
  // Push: the current frame becomes t-1 for the next call.
  feats_.insert(feats_.begin(), cur);
  poses_.insert(poses_.begin(), pose);
  feats_.resize(size_t(num_past_));
  poses_.resize(size_t(num_past_));
  return torch::cat(parts, 1);
}

}  // namespace hocc::models
