#include "baselines/bevdet.h"

#include "core/config.h"

namespace hocc::baselines {

BevDetConfig BevDetConfig::from_config(const ConfigNode& node, const models::ModelContext& ctx) {
  BevDetConfig c;
  // Camera-only by construction; the key is accepted so that configs (and the report) can say so.
  models::get_choice(node, "modality", "camera", {"camera"});
  c.camera = LssCameraConfig::from_config(node, 1.0);
  c.past_frames = models::get_int_in(node, "past_frames", c.past_frames, 0, 3);
  c.output_stride = models::read_output_stride(node, ctx.grid, c.output_stride);
  c.bev_stride = models::read_bev_stride(node, ctx.grid, c.output_stride);
  if (node.has("bev_encoder")) c.bev = models::BevEncoderConfig::from_config(node.child("bev_encoder"));
  if (node.has("head")) c.head = models::OccHeadConfig::from_config(node.child("head"));
  c.head.z_bins = ctx.grid.dims.z() / c.output_stride;
  c.head.upsample = c.bev_stride / c.output_stride;
  return c;
}

BevDetImpl::BevDetImpl(const BevDetConfig& cfg, const models::ModelContext& ctx)
    : LssBaseline("bevdet", "camera", ctx, cfg.output_stride, cfg.camera, cfg.past_frames,
                  bev_grid_at(ctx.grid, cfg.bev_stride)),
      cfg_(cfg),
      bev_(bev_grid_at(ctx.grid, cfg.bev_stride)) {
  bev_encoder_ =
      register_module("bev_encoder", models::BevEncoder(cfg.camera.context_channels * (1 + cfg.past_frames), cfg.bev));
  head_ = register_module("head", models::ChannelToHeightHead(cfg.bev.out_channels, ctx.num_classes, cfg.head));
  blocks_.insert(blocks_.end(), {"bev_encoder", "head"});
}

models::ModelOutput BevDetImpl::forward(const models::FrameBatch& in) {
  const GridSpec& g = ctx_.grid;
  LssCamera::Output cam = camera_.forward(in, bev_, g.min_m.z(), g.max_m.z(), is_training(), "BEVDet");
  torch::Tensor seq = history_.fuse(cam.bev, in.pose_or_identity(), in.sequence_start);
  torch::Tensor y;
  {
    models::MacScope sc("bev_encoder");
    y = bev_encoder_->forward(seq);
  }
  models::MacScope sc("head");
  return models::ModelOutput{head_->forward(y), cam.aux_loss};
}

void register_bevdet() {
  models::register_model(
      {"bevdet", "BEVDet4D-Depth", "camera",
       [](const ConfigNode& cfg, const models::ModelContext& ctx) -> std::shared_ptr<models::OccupancyModel> {
         return std::make_shared<BevDetImpl>(BevDetConfig::from_config(cfg, ctx), ctx);
       }});
}

}  // namespace hocc::baselines
