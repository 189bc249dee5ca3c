// BEVFusion-style camera + LiDAR occupancy baseline (models.md sections 9 and 13.6): the LSS camera
// branch (baselines/lss.h) pooled on a BEV twice as fine as the fused one and brought to it by
// BEVFusion's downsample block (Conv3x3, Conv3x3 stride 2, Conv3x3, each BN-ReLU); the PointPillars
// LiDAR branch of HumanoidOcc (pillar feature net and scatter, optionally its SECOND + SECONDFPN);
// the ConvFuser (Conv3x3 + BN + ReLU over the concatenated maps); an optional BEVDet4D temporal
// queue on the fused map (the report trains every model with 1 and 2 frames); the SECOND decoder +
// SECONDFPN on the fused map; the channel-to-height head shared with HumanoidOcc.
//
// Unlike HumanoidOcc, the camera features meet the LiDAR only by concatenation in the BEV plane,
// so this is the report's "simple fusion" reference.
//
// Config keys (configs/models/bevfusion_small.yaml):
//   model: bevfusion          seed: 0           modality: both (the only choice)
//   projection, image_size, image_backbone, fpn, depth, context_channels: the LSS camera branch
//                             (baselines/lss.h; depth.loss_weight default 0: BEVFusion's LSS has
//                             no depth supervision)
//   past_frames: 0..3         output_stride: 1 | 2 | 4
//   bev_stride: output_stride x 1 | 2 | 4 (fused BEV cell; the head upsamples to the output grid)
//   camera_downsample: 1 | 2  (the LSS pools on cells of bev_stride / camera_downsample voxels)
//   pillars: {max_points, max_pillars}   pfn_channels
//   lidar_backbone: SecondConfig | absent (absent: the PFN canvas is fused directly, as in
//                             BEVFusion-PointPillars)
//   fused_channels            decoder: SecondConfig   head: {height_channels, blocks3d, c2h_kernel}
#pragma once

#include <optional>

#include "baselines/lss.h"
#include "models/bev.h"
#include "models/pointpillars.h"

namespace hocc::baselines {

struct BevFusionConfig {
  LssCameraConfig camera;
  int64_t past_frames = 0;
  int64_t output_stride = 1;
  int64_t bev_stride = 1;
  int64_t camera_downsample = 2;
  int64_t max_points = 32, max_pillars = 30000;
  int64_t pfn_channels = 64;
  std::optional<models::SecondConfig> lidar_backbone;
  int64_t fused_channels = 256;
  models::SecondConfig decoder;
  models::OccHeadConfig head;
  static BevFusionConfig from_config(const ConfigNode& node, const models::ModelContext& ctx);
};

class BevFusionImpl : public LssBaseline {
 public:
  BevFusionImpl(const BevFusionConfig& cfg, const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  const models::BevGrid& bev_grid() const { return bev_; }
  const models::BevGrid& camera_grid() const { return cam_bev_; }

 private:
  BevFusionConfig cfg_;
  models::BevGrid bev_, cam_bev_;
  models::PillarGrid pillar_grid_;
  torch::nn::Sequential camera_down_{nullptr};
  models::PillarFeatureNet pfn_{nullptr};
  models::Second lidar_backbone_{nullptr};
  models::ConvBNAct fuser_{nullptr};
  models::Second decoder_{nullptr};
  models::ChannelToHeightHead head_{nullptr};
};

/// Registers "bevfusion" (BEVFusion) with the model registry (called by register_baselines()).
void register_bevfusion();

}  // namespace hocc::baselines
