// BEVDet4D-style camera-only occupancy baseline (models.md sections 3, 4, 10, 11, 13.4): image
// ResNet + FPN, a depth / context head (LSS's 1x1 conv, or BEVDepth's camera-aware CM_DepthNet
// with depth_net: {type: cm}, baselines/depth_net.h), the LSS view transformer (a depth
// distribution over distance bins per feature pixel, lifted along each pixel's ray and pooled into
// the BEV plane with the Z axis collapsed), the BEVDet4D temporal queue, the BEV encoder and the
// channel-to-height head shared with HumanoidOcc.
//
// The camera branch (images -> BEV, depth supervision) is baselines/lss.h; its depth loss is the
// report's BEVDet-Depth (models.md 3.5): LiDAR is used for that loss only, inference is camera-only.
//
// Not in this version: image and BEV augmentation of the camera branch beyond what FrameBatch carries.
//
// Config keys (configs/models/bevdet_small.yaml, bevdet_paper.yaml):
//   model: bevdet             seed: 0           modality: camera (the only choice)
//   projection: distortion_aware | pinhole
//   past_frames: 0..3         image_size: [W, H]        output_stride: 1 | 2 | 4
//   bev_stride: output_stride x 1 | 2 | 4 (BEV cell; the head upsamples to the output grid)
//   image_backbone, fpn, depth, context_channels, depth_encoder, depth_net: the LSS camera
//                                  branch (baselines/lss.h; depth.loss_weight default 1.0)
//   bev_encoder: BevEncoderConfig  head: {height_channels, blocks3d}
#pragma once

#include "baselines/lss.h"
#include "models/bev.h"

namespace hocc::baselines {

struct BevDetConfig {
  LssCameraConfig camera;
  int64_t past_frames = 1;
  int64_t output_stride = 1;
  int64_t bev_stride = 1;
  models::BevEncoderConfig bev;
  models::OccHeadConfig head;
  static BevDetConfig from_config(const ConfigNode& node, const models::ModelContext& ctx);
};

class BevDetImpl : public LssBaseline {
 public:
  BevDetImpl(const BevDetConfig& cfg, const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  const models::BevGrid& bev_grid() const { return bev_; }

 private:
  BevDetConfig cfg_;
  models::BevGrid bev_;
  models::BevEncoder bev_encoder_{nullptr};
  models::ChannelToHeightHead head_{nullptr};
};

/// Registers "bevdet" (BEVDet4D-Depth) with the model registry (called by register_baselines()).
void register_bevdet();

}  // namespace hocc::baselines
