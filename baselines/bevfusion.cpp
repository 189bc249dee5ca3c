#include "baselines/bevfusion.h"

#include "core/config.h"

namespace hocc::baselines {

BevFusionConfig BevFusionConfig::from_config(const ConfigNode& node, const models::ModelContext& ctx) {
  BevFusionConfig c;
  // Camera + LiDAR by construction; the key is accepted so that configs (and the report) can say so.
  models::get_choice(node, "modality", "both", {"both"});
  c.camera = LssCameraConfig::from_config(node, 0.0);
  c.past_frames = models::get_int_in(node, "past_frames", c.past_frames, 0, 3);
  c.output_stride = models::read_output_stride(node, ctx.grid, c.output_stride);
  c.bev_stride = models::read_bev_stride(node, ctx.grid, c.output_stride);
  c.camera_downsample = models::get_int_in(node, "camera_downsample", c.camera_downsample, 1, 2);
  if (node.has("pillars")) {
    ConfigNode p = node.child("pillars");
    c.max_points = models::get_int_in(p, "max_points", c.max_points, 1, 1024);
    c.max_pillars = models::get_int_in(p, "max_pillars", c.max_pillars, 1, 10000000);
    p.finish();
  }
  c.pfn_channels = models::get_int_in(node, "pfn_channels", c.pfn_channels, 1, 4096);
  if (node.has("lidar_backbone")) c.lidar_backbone = models::SecondConfig::from_config(node.child("lidar_backbone"));
  c.fused_channels = models::get_int_in(node, "fused_channels", c.fused_channels, 1, 4096);
  if (node.has("decoder")) c.decoder = models::SecondConfig::from_config(node.child("decoder"));
  if (node.has("head")) c.head = models::OccHeadConfig::from_config(node.child("head"));
  c.head.z_bins = ctx.grid.dims.z() / c.output_stride;
  c.head.upsample = c.bev_stride / c.output_stride;
  return c;
}

BevFusionImpl::BevFusionImpl(const BevFusionConfig& cfg, const models::ModelContext& ctx)
    : LssBaseline("bevfusion", "camera+lidar", ctx, cfg.output_stride, cfg.camera, cfg.past_frames,
                  bev_grid_at(ctx.grid, cfg.bev_stride)),
      cfg_(cfg),
      bev_(bev_grid_at(ctx.grid, cfg.bev_stride)) {
  const GridSpec& g = ctx.grid;
  const int64_t s = cfg.bev_stride, ds = cfg.camera_downsample;
  // The LSS cell is the fused cell / camera_downsample (finer than the dataset voxel when bev_stride is 1).
  cam_bev_ = models::BevGrid{g.min_m.x(), g.min_m.y(), g.voxel_m * double(s) / double(ds), bev_.nx * ds, bev_.ny * ds};
  pillar_grid_ = models::PillarGrid{g.min_m.x(), g.min_m.y(), g.min_m.z(), g.max_m.x(),    g.max_m.y(),    g.max_m.z(),
                                    bev_.cell_m, bev_.nx,     bev_.ny,     cfg.max_points, cfg.max_pillars};
  // BEVFusion's `downsample` block: the camera BEV to the LiDAR's resolution.
  const int64_t C = cfg.camera.context_channels;
  torch::nn::Sequential down;
  down->push_back(models::ConvBNAct(C, C, 3));
  down->push_back(models::ConvBNAct(C, C, 3, cfg.camera_downsample));
  down->push_back(models::ConvBNAct(C, C, 3));
  camera_down_ = register_module("camera_downsample", down);
  pfn_ = register_module("pillar_net", models::PillarFeatureNet(cfg.pfn_channels));
  blocks_.insert(blocks_.end(), {"camera_downsample", "pillar_net"});
  int64_t lidar_channels = cfg.pfn_channels;
  if (cfg.lidar_backbone) {
    lidar_backbone_ = register_module("lidar_backbone", models::Second(cfg.pfn_channels, *cfg.lidar_backbone));
    lidar_channels = lidar_backbone_->out_channels();
    blocks_.push_back("lidar_backbone");
  }
  fuser_ = register_module("fuser", models::ConvBNAct(C + lidar_channels, cfg.fused_channels, 3));
  decoder_ = register_module("decoder", models::Second(cfg.fused_channels * (1 + cfg.past_frames), cfg.decoder));
  head_ = register_module("head", models::ChannelToHeightHead(decoder_->out_channels(), ctx.num_classes, cfg.head));
  blocks_.insert(blocks_.end(), {"fuser", "decoder", "head"});
}

models::ModelOutput BevFusionImpl::forward(const models::FrameBatch& in) {
  const int64_t B = in.batch_size();
  TORCH_CHECK(int64_t(in.points.size()) == B, "BEVFusion: one point tensor per sample is needed");
  const GridSpec& g = ctx_.grid;
  LssCamera::Output cam = camera_.forward(in, cam_bev_, g.min_m.z(), g.max_m.z(), is_training(), "BEVFusion");
  torch::Tensor cam_bev;
  {
    models::MacScope sc("camera_downsample");
    cam_bev = camera_down_->forward(cam.bev);
  }
  torch::Tensor lidar_bev;
  {
    models::MacScope sc("pillar_net");
    models::Pillars p = models::voxelize(in.points, pillar_grid_);
    lidar_bev =
        models::scatter_pillars(pfn_->forward(models::decorate(p, pillar_grid_)), p.coords, B, bev_.nx, bev_.ny);
  }
  if (lidar_backbone_) {
    models::MacScope sc("lidar_backbone");
    lidar_bev = lidar_backbone_->forward(lidar_bev);
  }
  torch::Tensor fused;
  {
    models::MacScope sc("fuser");
    fused = fuser_->forward(torch::cat({cam_bev, lidar_bev}, 1));
  }
  torch::Tensor seq = history_.fuse(fused, in.pose_or_identity(), in.sequence_start);
  torch::Tensor y;
  {
    models::MacScope sc("decoder");
    y = decoder_->forward(seq);
  }
  models::MacScope sc("head");
  return models::ModelOutput{head_->forward(y), cam.aux_loss};
}

void register_bevfusion() {
  models::register_model(
      {"bevfusion", "BEVFusion", "camera+lidar",
       [](const ConfigNode& cfg, const models::ModelContext& ctx) -> std::shared_ptr<models::OccupancyModel> {
         return std::make_shared<BevFusionImpl>(BevFusionConfig::from_config(cfg, ctx), ctx);
       }});
}

}  // namespace hocc::baselines
