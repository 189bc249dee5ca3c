#include "baselines/fbocc.h"

#include "core/config.h"

namespace hocc::baselines {

namespace F = torch::nn::functional;
namespace nn = torch::nn;

FbOccConfig FbOccConfig::from_config(const ConfigNode& node, const models::ModelContext& ctx) {
  FbOccConfig c;
  models::get_choice(node, "modality", "camera", {"camera"});
  c.camera = LssCameraConfig::from_config(node, 1.0);
  c.past_frames = models::get_int_in(node, "past_frames", c.past_frames, 0, 3);
  c.output_stride = models::read_output_stride(node, ctx.grid, c.output_stride);
  const int64_t vs = c.voxel_stride = node.get<int64_t>("voxel_stride", c.voxel_stride);
  if (vs != 2 && vs != 4 && vs != 8) node.fail_key("voxel_stride", "expected 2, 4 or 8");
  if ((vs / 2) % c.output_stride)
    node.fail_key("voxel_stride",
                  "the head doubles the volume: voxel_stride / 2 must be a multiple of output_stride (" +
                      std::to_string(c.output_stride) + ")");
  const auto& d = ctx.grid.dims;
  if (d.x() % vs || d.y() % vs || d.z() % vs)
    node.fail_key("voxel_stride",
                  "the grid " + ctx.grid.describe() + " is not a whole number of voxel strides on every axis");

  // The cross-attention reads the context features: its width is C, one level.
  models::CrossAttnConfig& x = c.backward.cross;
  x.channels = c.camera.context_channels;
  x.levels = 1;
  x.heads = 4;
  x.points_per_anchor = 2;
  // Default anchors: the centres of 4 equal slabs of the grid's height (the humanoid grid: -1.2, -0.6, 0, 0.6).
  const double z0 = ctx.grid.min_m.z(), dz = (ctx.grid.max_m.z() - z0) / 4.0;
  x.z_anchors_m = {z0 + 0.5 * dz, z0 + 1.5 * dz, z0 + 2.5 * dz, z0 + 3.5 * dz};
  if (node.has("backward_projection")) {
    const ConfigNode bn = node.child("backward_projection");
    x.heads = models::get_int_in(bn, "heads", x.heads, 1, 64);
    x.points_per_anchor = models::get_int_in(bn, "points_per_anchor", x.points_per_anchor, 1, 32);
    if (bn.has("z_anchors_m")) x.z_anchors_m = models::get_double_list(bn, "z_anchors_m");
    if (x.z_anchors_m.empty()) bn.fail_key("z_anchors_m", "at least one anchor height is needed");
    c.backward.self_points = models::get_int_in(bn, "self_points", c.backward.self_points, 1, 32);
    c.backward.ffn_channels = models::get_int_in(bn, "ffn_channels", 4 * x.channels, 1, 16384);
    c.backward.dropout = bn.get<double>("dropout", c.backward.dropout);
    if (!(c.backward.dropout >= 0 && c.backward.dropout < 1))
      bn.fail_key("dropout", "expected a probability in [0, 1)");
    if (x.channels % x.heads) bn.fail_key("heads", "context_channels must be divisible by heads");
    bn.finish();
  } else if (x.channels % x.heads) {
    node.fail_key("context_channels", "must be divisible by the backward projection's 4 heads");
  }
  if (c.backward.ffn_channels == 0) c.backward.ffn_channels = 4 * x.channels;
  x.dropout = c.backward.dropout;
  if (node.has("voxel_encoder")) c.encoder = VoxelEncoderConfig::from_config(node.child("voxel_encoder"));
  if (node.has("head")) {
    const ConfigNode hn = node.child("head");
    c.head_channels = models::get_int_in(hn, "channels", c.head_channels, 1, 4096);
    hn.finish();
  }
  return c;
}

torch::Tensor depth_at_anchors(const torch::Tensor& depth, const torch::Tensor& uv, const torch::Tensor& distance_m,
                               const torch::Tensor& bins_m, int64_t W_in, int64_t H_in) {
  const int64_t BN = depth.size(0), D = depth.size(1), fH = depth.size(2), fW = depth.size(3);
  const int64_t Q = uv.size(2);
  TORCH_CHECK(uv.size(0) * uv.size(1) == BN && D >= 2 && bins_m.size(0) == D, "depth_at_anchors: shapes");
  const double lo = bins_m[0].item<double>(), step = (bins_m[D - 1].item<double>() - lo) / double(D - 1);
  torch::Tensor bn = torch::arange(BN, torch::kLong).view({BN, 1});
  torch::Tensor k =
      torch::round((distance_m.to(torch::kDouble).reshape({BN, Q}) - lo) / step).clamp(0, D - 1).to(torch::kLong);
  // Feature-grid coordinates of the input pixels (align_corners: the frustum's linspace); invalid
  // projections (non-finite, far outside) are parked outside the grid and sample 0.
  auto coord = [&](int64_t axis, int64_t f, int64_t in) {
    torch::Tensor c = uv.select(3, axis).to(torch::kDouble).reshape({BN, Q}) * (double(f - 1) / double(in - 1));
    return torch::nan_to_num(c, -2.0, -2.0, -2.0).clamp(-2.0, double(f + 1));
  };
  torch::Tensor x = coord(0, fW, W_in), y = coord(1, fH, H_in);
  torch::Tensor x0 = torch::floor(x), y0 = torch::floor(y);
  torch::Tensor fx = x - x0, fy = y - y0;
  torch::Tensor flat = depth.reshape({-1});
  torch::Tensor out = torch::zeros({BN, Q}, depth.options());
  for (int64_t dy = 0; dy < 2; ++dy)
    for (int64_t dx = 0; dx < 2; ++dx) {
      torch::Tensor xi = (x0 + double(dx)).to(torch::kLong), yi = (y0 + double(dy)).to(torch::kLong);
      torch::Tensor inside = (xi >= 0) & (xi < fW) & (yi >= 0) & (yi < fH);
      torch::Tensor w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * inside.to(torch::kDouble);
      torch::Tensor idx = ((bn * D + k) * fH + yi.clamp(0, fH - 1)) * fW + xi.clamp(0, fW - 1);
      out = out + flat.index_select(0, idx.reshape({-1})).view({BN, Q}) * w.to(depth.scalar_type());
    }
  return out.view({uv.size(0), uv.size(1), Q});
}

BackwardProjectionImpl::BackwardProjectionImpl(const BackwardProjectionConfig& cfg, int64_t C,
                                               const models::BevGrid& g) {
  // nn.Embedding's N(0, 1), as FB-OCC's bev_embedding.
  embedding = register_parameter("embedding", torch::randn({1, C, g.nx, g.ny}));
  position = register_module("position", models::BevPosition(C, g.nx, g.ny));
  self_attn = register_module("self_attn", models::BevSelfAttention(C, cfg.cross.heads, cfg.self_points));
  cross_attn = register_module("cross_attn", models::SpatialCrossAttention(cfg.cross, C));
  norm1 = register_module("norm1", nn::LayerNorm(nn::LayerNormOptions({C})));
  norm2 = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({C})));
  norm3 = register_module("norm3", nn::LayerNorm(nn::LayerNormOptions({C})));
  ffn1 = register_module("ffn1", nn::Linear(C, cfg.ffn_channels));
  ffn2 = register_module("ffn2", nn::Linear(cfg.ffn_channels, C));
  drop = register_module("drop", nn::Dropout(cfg.dropout));
}

torch::Tensor BackwardProjectionImpl::forward(const torch::Tensor& lss_bev, const torch::Tensor& context,
                                              const models::CameraProjection& proj, int64_t N,
                                              const torch::Tensor& anchor_weight) {
  // LayerNorm over channels of a [B, C, X, Y] map.
  auto ln = [](nn::LayerNorm& n, const torch::Tensor& x) {
    return n->forward(x.permute({0, 2, 3, 1})).permute({0, 3, 1, 2});
  };
  torch::Tensor q = embedding + lss_bev + position->forward();
  q = ln(norm1, q + drop->forward(self_attn->forward(q, q)));
  q = ln(norm2, q + cross_attn->forward(q, {context}, proj, N, anchor_weight));  // SCA has its own dropout
  torch::Tensor h = q.permute({0, 2, 3, 1});
  h = norm3->forward(h + drop->forward(models::counted(ffn2, drop->forward(torch::relu(models::counted(ffn1, h))))));
  return h.permute({0, 3, 1, 2}).contiguous();
}

FbOccImpl::FbOccImpl(const FbOccConfig& cfg, const models::ModelContext& ctx)
    : LssBaseline("fbocc", "camera", ctx, cfg.output_stride, cfg.camera, cfg.past_frames,
                  bev_grid_at(ctx.grid, cfg.voxel_stride)),
      cfg_(cfg),
      grid_(bev_grid_at(ctx.grid, cfg.voxel_stride)),
      nz_(ctx.grid.dims.z() / cfg.voxel_stride) {
  const int64_t C = cfg.camera.context_channels;
  backward_ = register_module("backward_projection", BackwardProjection(cfg.backward, C, grid_));
  anchors_ = register_buffer("anchors", backward_->cross_attn->anchors(grid_));
  blocks_.push_back("backward_projection");
  if (cfg.past_frames > 0) {
    history_fuse_ =
        register_module("history", ConvNorm3d(C * (1 + cfg.past_frames), C, 1, 1, ConvNorm3dImpl::Norm::kBatch));
    blocks_.push_back("history");
  }
  encoder_ = register_module("voxel_encoder", ResNet3D(C, cfg.encoder));
  neck_ = register_module("voxel_neck", FPN3D(cfg.encoder.channels, cfg.encoder.fpn_channels));
  head_ = register_module("head", FbOccHead(cfg.encoder.fpn_channels, int64_t(cfg.encoder.channels.size()),
                                            cfg.head_channels, ctx.num_classes));
  blocks_.insert(blocks_.end(), {"voxel_encoder", "voxel_neck", "head"});
}

models::ModelOutput FbOccImpl::forward(const models::FrameBatch& in) {
  const GridSpec& g = ctx_.grid;
  LssCamera::Lifted l = camera_.lift(in, is_training(), "FB-OCC");
  const int64_t B = in.batch_size(), N = in.images.size(1), C = cfg_.camera.context_channels;
  const int64_t Z = nz_, X = grid_.nx, Y = grid_.ny;
  // Forward projection: depth x context into the volume [B, C, Z, X, Y].
  torch::Tensor vol = lss_pool_3d(l.depth, l.context, l.points_ego, l.valid, grid_, g.min_m.z(), g.max_m.z(), Z);
  {
    models::MacScope sc("backward_projection");
    // Anchors in the (augmented) ego frame, mapped back to the true ego frame of the cameras.
    torch::Tensor ref = models::unaugment_points(anchors_.unsqueeze(0).expand({B, anchors_.size(0), 3}), in.lidar_aug);
    const models::CameraProjection proj =
        models::project_to_cameras(ref, in.cameras, in.T_ego_from_cam, in.img_aug, cfg_.camera.image_w,
                                   cfg_.camera.image_h, cfg_.camera.projection);
    // Distance from each camera centre (the LSS bins are along the unit ray).
    torch::Tensor centres = in.T_ego_from_cam.to(torch::kDouble).slice(2, 0, 3).select(3, 3);         // [B, N, 3]
    torch::Tensor dist = (ref.to(torch::kDouble).unsqueeze(1) - centres.unsqueeze(2)).norm(2, {-1});  // [B, N, Q]
    torch::Tensor weight =
        depth_at_anchors(l.depth, proj.uv, dist, camera_.bins(), cfg_.camera.image_w, cfg_.camera.image_h);
    torch::Tensor bev = backward_->forward(vol.mean(2), l.context, proj, N, weight);
    vol = vol + bev.unsqueeze(2);  // re-add to every Z slab
  }
  if (history_fuse_) {
    models::MacScope sc("history");
    // Z folded into channels (c * Z + z) so that the planar BEV queue warps every slab alike.
    torch::Tensor seq = history_.fuse(vol.reshape({B, C * Z, X, Y}), in.pose_or_identity(), in.sequence_start);
    vol = history_fuse_->forward(seq.view({B, -1, Z, X, Y}));  // [B, (1 + K) C, Z, X, Y] -> C
  }
  std::vector<torch::Tensor> feats;
  {
    models::MacScope sc("voxel_encoder");
    feats = encoder_->forward(vol);
  }
  {
    models::MacScope sc("voxel_neck");
    feats = neck_->forward(feats);
  }
  models::MacScope sc("head");
  torch::Tensor logits = head_->forward(feats);  // [B, K, 2 Z, 2 X, 2 Y]
  const GridSpec og = output_grid();
  const std::vector<int64_t> size{og.dims.z(), og.dims.x(), og.dims.y()};
  if (!logits.sizes().slice(2).equals(size))
    logits =
        F::interpolate(logits, F::InterpolateFuncOptions().size(size).mode(torch::kTrilinear).align_corners(false));
  return models::ModelOutput{logits.permute({0, 1, 3, 4, 2}), l.aux_loss};  // -> [B, K, X, Y, Z]
}

void register_fbocc() {
  models::register_model(
      {"fbocc", "FB-OCC", "camera",
       [](const ConfigNode& cfg, const models::ModelContext& ctx) -> std::shared_ptr<models::OccupancyModel> {
         return std::make_shared<FbOccImpl>(FbOccConfig::from_config(cfg, ctx), ctx);
       }});
}

}  // namespace hocc::baselines
