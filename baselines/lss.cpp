#include "baselines/lss.h"

#include <algorithm>
#include <cmath>

#include "core/config.h"
#include "models/depth_supervision.h"
#include "models/point_label_loss.h"

namespace hocc::baselines {

using models::ProjectionMode;

LssCameraConfig LssCameraConfig::from_config(const ConfigNode& node, double depth_loss_weight) {
  LssCameraConfig c;
  c.depth_loss_weight = depth_loss_weight;
  c.projection = models::parse_projection_mode(
      models::get_choice(node, "projection", "distortion_aware", {"distortion_aware", "pinhole"}),
      node.where("projection"));
  models::read_image_size(node, &c.image_w, &c.image_h);
  if (!node.has("image_backbone")) node.fail_key("image_backbone", "required (the LSS camera branch)");
  c.backbone = models::ResNetConfig::from_config(node.child("image_backbone"));
  if (node.has("fpn")) c.fpn = models::FPNConfig::from_config(node.child("fpn"));
  if (node.has("depth")) {
    const ConfigNode dn = node.child("depth");
    c.depth_min_m = dn.get<double>("min_m", c.depth_min_m);
    c.depth_max_m = dn.get<double>("max_m", c.depth_max_m);
    c.depth_bins = models::get_int_in(dn, "bins", c.depth_bins, 2, 512);
    c.depth_loss_weight = dn.get<double>("loss_weight", c.depth_loss_weight);
    if (!(c.depth_loss_weight >= 0 && std::isfinite(c.depth_loss_weight))) dn.fail_key("loss_weight", "must be >= 0");
    c.depth_target_occupancy = models::get_choice(dn, "target", "lidar", {"lidar", "occupancy"}) == "occupancy";
    c.depth_ray_input = dn.get<bool>("ray_input", false);
    c.depth_oracle = dn.get<bool>("lidar_oracle", false);
    if (!(c.depth_min_m > 0 && c.depth_max_m > c.depth_min_m && std::isfinite(c.depth_max_m)))
      dn.fail("expected 0 < min_m < max_m (metres along the ray)");
    dn.finish();
  }
  c.context_channels = models::get_int_in(node, "context_channels", c.context_channels, 1, 4096);
  if (node.has("depth_encoder")) {
    const ConfigNode en = node.child("depth_encoder");
    c.encoder_channels = models::get_int_in(en, "channels", 256, 1, 4096);
    c.encoder_convs = models::get_int_in(en, "convs", 2, 1, 16);
    en.finish();
  }
  if (node.has("depth_net")) c.depth_net = DepthNetConfig::from_config(node.child("depth_net"));
  c.image_semantic_aux = node.get<double>("image_semantic_aux", 0.0);
  if (!(c.image_semantic_aux >= 0 && std::isfinite(c.image_semantic_aux)))
    node.fail_key("image_semantic_aux", "must be >= 0");
  c.aux_points = models::get_int_in(node, "aux_points", c.aux_points, 1, 1000000);
  if (c.depth_net.cm && c.encoder_convs > 0)
    node.fail_key("depth_encoder", "not with depth_net type cm (its reduce_conv takes the FPN features)");
  return c;
}

Frustum frustum_rays(const std::vector<CameraModel>& cams, const torch::Tensor& img_aug, int64_t B, int64_t W_in,
                     int64_t H_in, int64_t fW, int64_t fH, ProjectionMode mode) {
  const int64_t N = int64_t(cams.size());
  const int64_t P = fW * fH;
  torch::Tensor rays = torch::zeros({B, N, P, 3}, torch::kDouble);
  torch::Tensor valid = torch::zeros({B, N, P}, torch::kBool);
  auto ra = rays.accessor<double, 4>();
  auto va = valid.accessor<bool, 3>();
  torch::Tensor aug = img_aug.defined() ? img_aug.to(torch::kDouble).contiguous() : torch::Tensor();
  for (int64_t b = 0; b < B; ++b)
    for (int64_t n = 0; n < N; ++n) {
      const CameraModel& c = cams[size_t(n)];
      torch::Tensor A = aug.defined() ? aug[b][n] : models::resize_aug(c, W_in, H_in);
      Eigen::Matrix3d M;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M(i, j) = A[i][j].item<double>();
      const Eigen::Matrix3d Minv = M.inverse();  // input pixels -> full-resolution pixels
      for (int64_t i = 0; i < fH; ++i)
        for (int64_t j = 0; j < fW; ++j) {
          // linspace(0, W_in - 1, fW): BEVDet's frustum, not the feature cells' centres (3.2).
          const double u_in = fW > 1 ? double(j) * double(W_in - 1) / double(fW - 1) : 0.0;
          const double v_in = fH > 1 ? double(i) * double(H_in - 1) / double(fH - 1) : 0.0;
          const Eigen::Vector3d h = Minv * Eigen::Vector3d(u_in, v_in, 1.0);
          const Eigen::Vector2d uv(h.x() / h.z(), h.y() / h.z());
          Eigen::Vector3d ray;
          bool ok;
          if (mode == ProjectionMode::kDistortionAware) {
            ok = c.unproject(uv, &ray) && std::acos(std::clamp(ray.z(), -1.0, 1.0)) <= c.max_theta_rad;
          } else {
            ray = Eigen::Vector3d((uv.x() - c.cx) / c.fx, (uv.y() - c.cy) / c.fy, 1.0).normalized();
            ok = true;
          }
          if (!ok || !ray.allFinite()) continue;
          const int64_t p = i * fW + j;
          for (int k = 0; k < 3; ++k) ra[b][n][p][k] = ray[k];
          va[b][n][p] = true;
        }
    }
  return {rays, valid};
}

torch::Tensor lift_points(const torch::Tensor& rays, const torch::Tensor& T_ego_from_cam, const torch::Tensor& bins_m,
                          const torch::Tensor& lidar_aug) {
  const int64_t B = rays.size(0), N = rays.size(1), D = bins_m.size(0);
  torch::Tensor T = T_ego_from_cam.to(torch::kDouble);  // [B, N, 4, 4]
  torch::Tensor R = T.slice(2, 0, 3).slice(3, 0, 3), t = T.slice(2, 0, 3).select(3, 3);
  torch::Tensor dirs = torch::matmul(rays.to(torch::kDouble), R.transpose(2, 3));  // [B, N, P, 3] ego directions
  torch::Tensor pts = bins_m.to(torch::kDouble).view({1, 1, D, 1, 1}) * dirs.unsqueeze(2) + t.view({B, N, 1, 1, 3});
  if (lidar_aug.defined()) {
    torch::Tensor A = lidar_aug.to(torch::kDouble);
    pts = torch::matmul(pts, A.slice(1, 0, 3).slice(2, 0, 3).transpose(1, 2).view({B, 1, 1, 3, 3})) +
          A.slice(1, 0, 3).select(2, 3).view({B, 1, 1, 1, 3});
  }
  return pts;
}

torch::Tensor ego_ray_channels(const Frustum& frustum, const torch::Tensor& T_ego_from_cam, int64_t fH, int64_t fW) {
  const int64_t B = frustum.rays.size(0), N = frustum.rays.size(1);
  torch::Tensor R = T_ego_from_cam.to(torch::kDouble).slice(2, 0, 3).slice(3, 0, 3);  // [B, N, 3, 3]
  torch::Tensor dirs = torch::matmul(frustum.rays, R.transpose(2, 3));                // [B, N, P, 3]
  dirs = dirs * frustum.valid.unsqueeze(3).to(torch::kDouble);                        // no ray: 0
  return dirs.permute({0, 1, 3, 2}).reshape({B * N, 3, fH, fW}).to(torch::kFloat);
}

torch::Tensor lss_pool_3d(const torch::Tensor& depth, const torch::Tensor& context, const torch::Tensor& points_ego,
                          const torch::Tensor& valid, const models::BevGrid& bev, double z_min_m, double z_max_m,
                          int64_t nz) {
  const int64_t B = points_ego.size(0), N = points_ego.size(1), D = points_ego.size(2), P = points_ego.size(3);
  const int64_t C = context.size(1);
  TORCH_CHECK(nz >= 1 && z_max_m > z_min_m, "lss_pool_3d: need nz >= 1 slabs over z_min_m < z_max_m");
  TORCH_CHECK(depth.size(0) == B * N && depth.size(1) == D && depth.size(2) * depth.size(3) == P,
              "lss_pool: depth must be [B N, D, fH, fW] matching points_ego");
  TORCH_CHECK(context.size(0) == B * N && context.size(2) * context.size(3) == P, "lss_pool: context shape");
  torch::Tensor pts = points_ego.detach();
  torch::Tensor ix = torch::floor((pts.select(4, 0) - bev.x_min) / bev.cell_m).to(torch::kLong);
  torch::Tensor iy = torch::floor((pts.select(4, 1) - bev.y_min) / bev.cell_m).to(torch::kLong);
  torch::Tensor z = pts.select(4, 2);
  // The slab of z in [z_min_m, z_max_m); the clamp only catches rounding at the top edge.
  torch::Tensor iz = torch::floor((z - z_min_m) * (double(nz) / (z_max_m - z_min_m))).to(torch::kLong).clamp(0, nz - 1);
  // Filter before gathering (14.4 pitfall 4): inside the grid on every axis, from a valid pixel.
  torch::Tensor kept = (ix >= 0) & (ix < bev.nx) & (iy >= 0) & (iy < bev.ny) & (z >= z_min_m) & (z < z_max_m) &
                       valid.unsqueeze(2);             // [B, N, D, P]
  torch::Tensor idx = torch::nonzero(kept.flatten());  // [K, 1], ascending: the summation order is fixed
  torch::Tensor flat = idx.select(1, 0);
  // Decompose the flat index (b, n, d, p) of [B, N, D, P].
  torch::Tensor p = flat.remainder(P);
  torch::Tensor d = flat.div(P, "floor").remainder(D);
  torch::Tensor bn = flat.div(P * D, "floor");
  torch::Tensor b = bn.div(N, "floor");
  torch::Tensor ranks_depth = (bn * D + d) * P + p;  // into depth [BN, D, P]
  torch::Tensor ranks_feat = bn * P + p;             // into context rows [BN * P, C]
  // Voxel (b, z, x, y) of the channels-last accumulator [B, nz, X, Y, C].
  torch::Tensor ranks_vox =
      ((b * nz + iz.flatten().index_select(0, flat)) * bev.nx + ix.flatten().index_select(0, flat)) * bev.ny +
      iy.flatten().index_select(0, flat);
  torch::Tensor feat_rows = context.flatten(2).permute({0, 2, 1}).reshape({B * N * P, C});
  torch::Tensor vals =
      feat_rows.index_select(0, ranks_feat) * depth.reshape({-1}).index_select(0, ranks_depth).unsqueeze(1);
  // Channels-last accumulation (14.4 pitfall 5), then one permute.
  torch::Tensor acc = torch::zeros({B * nz * bev.nx * bev.ny, C}, context.options()).index_add(0, ranks_vox, vals);
  return acc.view({B, nz, bev.nx, bev.ny, C}).permute({0, 4, 1, 2, 3}).contiguous();
}

torch::Tensor lss_pool(const torch::Tensor& depth, const torch::Tensor& context, const torch::Tensor& points_ego,
                       const torch::Tensor& valid, const models::BevGrid& bev, double z_min_m, double z_max_m) {
  return lss_pool_3d(depth, context, points_ego, valid, bev, z_min_m, z_max_m, 1).squeeze(2);
}

LssCamera::LssCamera(torch::nn::Module& owner, const LssCameraConfig& cfg, int64_t num_classes) : cfg_(cfg) {
  backbone_ = owner.register_module("image_backbone", models::ResNet(cfg.backbone));
  std::vector<int64_t> chans;
  for (auto st : cfg.backbone.out_stages) chans.push_back(cfg.backbone.stage_channels(st));
  fpn_ = owner.register_module("image_neck", models::FPN(chans, cfg.fpn));
  int64_t in = cfg.fpn.out_channels + (cfg.depth_ray_input ? 3 : 0);
  if (cfg.encoder_convs > 0) {
    torch::nn::Sequential enc;
    for (int64_t k = 0; k < cfg.encoder_convs; ++k, in = cfg.encoder_channels)
      enc->push_back(models::ConvBNAct(in, cfg.encoder_channels, 3));
    depth_encoder_ = owner.register_module("depth_encoder", enc);
  }
  if (cfg.depth_net.cm)
    cm_depth_net_ =
        owner.register_module("depth_net", CmDepthNet(in, cfg.depth_bins, cfg.context_channels, cfg.depth_net));
  else
    depth_net_ = owner.register_module(
        "depth_net", torch::nn::Conv2d(torch::nn::Conv2dOptions(in, cfg.depth_bins + cfg.context_channels, 1)));
  if (cfg.image_semantic_aux > 0)
    semantic_aux_ = owner.register_module("image_aux", torch::nn::Linear(cfg.context_channels, num_classes));
  // Bin centres: arange(min, max, step) with D bins (models.md 3.2), along the unit ray.
  const double step = (cfg.depth_max_m - cfg.depth_min_m) / double(cfg.depth_bins);
  bins_ = owner.register_buffer("depth_bins", torch::arange(cfg.depth_bins, torch::kDouble) * step + cfg.depth_min_m);
}

std::vector<std::string> LssCamera::block_names() const {
  std::vector<std::string> names{"image_backbone", "image_neck"};
  if (depth_encoder_) names.push_back("depth_encoder");
  names.push_back("depth_net");
  if (semantic_aux_) names.push_back("image_aux");
  return names;
}

LssCamera::Lifted LssCamera::lift(const models::FrameBatch& in, bool training, const std::string& who) {
  const int64_t B = in.batch_size();
  TORCH_CHECK(in.images.defined() && in.images.dim() == 5, who, ": images must be [B, N, 3, H, W]");
  const int64_t N = in.images.size(1);
  TORCH_CHECK(int64_t(in.cameras.size()) == N, who, ": ", in.cameras.size(), " camera models for ", N, " images");
  TORCH_CHECK(in.images.size(3) == cfg_.image_h && in.images.size(4) == cfg_.image_w, who, ": images must be ",
              cfg_.image_w, "x", cfg_.image_h, " (W x H)");
  std::vector<torch::Tensor> feats;
  {
    models::MacScope sc("image_backbone");
    feats = backbone_->forward(in.images.flatten(0, 1));
  }
  {
    models::MacScope sc("image_neck");
    feats = fpn_->forward(feats);
  }
  torch::Tensor x = feats[0];
  const int64_t D = cfg_.depth_bins, fH = x.size(2), fW = x.size(3);
  Frustum fr = frustum_rays(in.cameras, in.img_aug, B, cfg_.image_w, cfg_.image_h, fW, fH, cfg_.projection);
  if (cfg_.depth_ray_input) x = torch::cat({x, ego_ray_channels(fr, in.T_ego_from_cam, fH, fW).to(x.dtype())}, 1);
  if (depth_encoder_) {
    models::MacScope sc("depth_encoder");
    x = depth_encoder_->forward(x);
  }
  Lifted out;
  {
    models::MacScope sc("depth_net");
    if (cm_depth_net_) {
      CmDepthNetImpl::Output o = cm_depth_net_->forward(x, camera_vector(in, cfg_.image_w, cfg_.image_h));
      out.depth = o.depth;
      out.context = o.context;
    } else {
      x = models::counted(depth_net_, x);  // [BN, D + C, fH, fW]
      out.depth = torch::softmax(x.slice(1, 0, D), 1);
      out.context = x.slice(1, D, D + cfg_.context_channels);
    }
  }

  // Lift: every (bin, pixel) point in the ego frame; BEV augmentation (lidar_aug) applied forward.
  out.points_ego = lift_points(fr.rays, in.T_ego_from_cam, bins_, in.lidar_aug);
  out.valid = fr.valid;
  const models::DepthBins bins{cfg_.depth_min_m, (cfg_.depth_max_m - cfg_.depth_min_m) / double(D), D};
  if (cfg_.depth_oracle) {
    // A diagnostic of the lift, not a camera-only model: the true depth where the sweep has it.
    TORCH_CHECK(int64_t(in.points.size()) == B, who, ": depth.lidar_oracle needs the frame's LiDAR points");
    const torch::Tensor t = models::lidar_depth_bins(in.points, in.lidar_aug, in.cameras, in.T_ego_from_cam, in.img_aug,
                                                     cfg_.image_w, cfg_.image_h, fW, fH, bins,
                                                     cfg_.projection);  // [BN, fH, fW], 0 = no point
    const torch::Tensor onehot =
        torch::nn::functional::one_hot((t - 1).clamp_min(0), D).permute({0, 3, 1, 2}).to(out.depth.dtype());
    out.depth = onehot * (t > 0).unsqueeze(1).to(out.depth.dtype());
  }
  if (training && cfg_.depth_loss_weight > 0) {
    torch::Tensor target;  // stays undefined without labels (occupancy) or points (lidar)
    if (cfg_.depth_target_occupancy && in.labels.defined())
      target = models::occupancy_depth_bins(in.labels, label_grid_, free_id_, ignore_id_, out.points_ego, out.valid, fW,
                                            fH, bins);
    else if (!cfg_.depth_target_occupancy && int64_t(in.points.size()) == B)
      target = models::lidar_depth_bins(in.points, in.lidar_aug, in.cameras, in.T_ego_from_cam, in.img_aug,
                                        cfg_.image_w, cfg_.image_h, fW, fH, bins, cfg_.projection);
    if (target.defined()) out.aux_loss = cfg_.depth_loss_weight * models::depth_bce_loss(out.depth, target);
  }
  // The point labels come with the training loader only.
  if (training && semantic_aux_ && int64_t(in.point_labels.size()) == B) {
    torch::Tensor l =
        cfg_.image_semantic_aux *
        models::image_point_label_loss(out.context, semantic_aux_, in.points, in.point_labels, in.lidar_aug, in.cameras,
                                       in.T_ego_from_cam, in.img_aug, cfg_.image_w, cfg_.image_h, cfg_.projection,
                                       cfg_.aux_points, free_id_, ignore_id_);
    out.aux_loss = out.aux_loss.defined() ? out.aux_loss + l : l;
  }
  return out;
}

LssCamera::Output LssCamera::forward(const models::FrameBatch& in, const models::BevGrid& bev, double z_min_m,
                                     double z_max_m, bool training, const std::string& who) {
  Lifted l = lift(in, training, who);
  return Output{lss_pool(l.depth, l.context, l.points_ego, l.valid, bev, z_min_m, z_max_m), l.aux_loss};
}

models::BevGrid bev_grid_at(const GridSpec& g, int64_t stride) {
  return models::BevGrid{g.min_m.x(), g.min_m.y(), g.voxel_m * double(stride), g.dims.x() / stride,
                         g.dims.y() / stride};
}

LssBaseline::LssBaseline(std::string name, std::string modality, const models::ModelContext& ctx, int64_t output_stride,
                         const LssCameraConfig& camera, int64_t past_frames, const models::BevGrid& history_grid)
    : ctx_(ctx),
      history_(past_frames, history_grid),
      name_(std::move(name)),
      modality_(std::move(modality)),
      output_stride_(output_stride) {
  camera_ = LssCamera(*this, camera, ctx.num_classes);
  camera_.set_label_grid(output_grid(), ctx.free_id, ctx.ignore_id);
  blocks_ = camera_.block_names();
}

GridSpec LssBaseline::output_grid() const {
  const GridSpec& g = ctx_.grid;
  return GridSpec::from_range(g.min_m, g.max_m, g.voxel_m * double(output_stride_), name_ + " output grid");
}

}  // namespace hocc::baselines
