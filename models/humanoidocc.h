// HumanoidOcc (models.md section 13.3): camera ResNet + FPN, LiDAR PointPillars + SECOND, fusion
// by deformable spatial cross-attention from LiDAR BEV queries to the camera features
// (distortion-aware reference-point projection), a streaming temporal queue, a BEV encoder and
// the channel-to-height head.
//
// Config keys (configs/models/humanoidocc_{small,paper}.yaml):
//   model: humanoidocc        seed: 0
//   modality: both | camera | lidar
//   projection: distortion_aware | pinhole
//   image_input: raw | undistorted      (undistorted: images remapped by ImageUndistorter and
//                                        projected with the pinhole model)
//   past_frames: 0..3                   image_size: [W, H]
//   output_stride: 1 | 2 | 4            (output voxel = stride x dataset voxel)
//   bev_stride: output_stride x 1|2|4   (BEV cell = stride x dataset voxel; the head upsamples)
//   lidar_skip: none | occupancy | occupancy_intensity
//                                       (the sweep voxelised on the output grid, with the mean
//                                        intensity per voxel, joins the head's 3D volume: the
//                                        geometry the pillars' max over points cannot keep)
//   painting: {aux, local_channels, hidden} | false
//                                       (the sweep's voxels classified from the image features at
//                                        their projection, added to the logits there; modality both)
//   image_backbone: ResNetConfig        fpn: FPNConfig
//   pillars: {max_points, max_pillars}  pfn_channels
//   second: SecondConfig                query_channels (C_q)
//   cross_attention: CrossAttnConfig (channels must equal query_channels)
//   fused_channels (C_f)                bev_encoder: BevEncoderConfig
//   head: {height_channels, blocks3d, c2h_kernel}   (z_bins = grid Z / output_stride)
#pragma once

#include "models/attention.h"
#include "models/backbone.h"
#include "models/bev.h"
#include "models/model.h"
#include "models/point_painting.h"
#include "models/pointpillars.h"

namespace hocc::models {

struct HumanoidOccConfig {
  bool use_camera = true, use_lidar = true;
  ProjectionMode projection = ProjectionMode::kDistortionAware;
  bool undistorted_input = false;
  int64_t past_frames = 1;
  int64_t image_w = 960, image_h = 768;
  int64_t output_stride = 1;
  int64_t bev_stride = 1;
  int64_t lidar_skip_channels = 0;  ///< 0 (none), 1 (occupancy), 2 (occupancy + intensity)
  ResNetConfig backbone;
  FPNConfig fpn;
  int64_t max_points = 32, max_pillars = 30000;
  int64_t pfn_channels = 64;
  SecondConfig second;
  int64_t query_channels = 128;
  CrossAttnConfig attention;
  int64_t fused_channels = 64;
  BevEncoderConfig bev;
  OccHeadConfig head;
  /// Auxiliary point-label losses (training only; models/point_label_loss.h): weight of the
  /// cross-entropy of the image features (FPN level 0) and of the LiDAR BEV features at the
  /// annotated points; 0 = off (no classifier is built). At most aux_points points per frame.
  double image_semantic_aux = 0, lidar_semantic_aux = 0;
  int64_t aux_points = 4096;
  /// Painted sweep voxels (models/point_painting.h): the `painting` key; off when absent.
  bool painting = false;
  PaintingConfig paint;
  /// Reads every key above from a model config (the `model` and `seed` keys are the registry's).
  static HumanoidOccConfig from_config(const ConfigNode& node, const ModelContext& ctx);
};

class HumanoidOccImpl : public OccupancyModel {
 public:
  HumanoidOccImpl(const HumanoidOccConfig& cfg, const ModelContext& ctx);
  ModelOutput forward(const FrameBatch& batch) override;
  void reset_history() override { history_.reset(); }
  void set_history_enabled(bool on) override { history_.set_enabled(on); }
  GridSpec output_grid() const override;
  int64_t output_stride() const override { return cfg_.output_stride; }
  std::pair<int64_t, int64_t> image_size() const override;
  bool undistorted_input() const override { return cfg_.use_camera && cfg_.undistorted_input; }
  std::vector<std::string> blocks() const override { return blocks_; }
  std::string name() const override { return "humanoidocc"; }
  std::string modality() const override;
  const HumanoidOccConfig& config() const { return cfg_; }
  const BevGrid& bev_grid() const { return bev_; }

 private:
  HumanoidOccConfig cfg_;
  ModelContext ctx_;
  BevGrid bev_;
  PillarGrid pillar_grid_;
  std::vector<std::string> blocks_;
  HistoryQueue history_;
  torch::Tensor anchors_;  ///< [X*Y*A, 3] ego-frame reference points (buffer)
  ResNet backbone_{nullptr};
  FPN fpn_{nullptr};
  PillarFeatureNet pfn_{nullptr};
  Second second_{nullptr};
  ConvBNAct lidar_proj_{nullptr};
  BevPosition pos_{nullptr};
  torch::Tensor query_embed_;  ///< [1, C_q, 1, 1] camera-only query (no LiDAR features)
  SpatialCrossAttention attention_{nullptr};
  ConvBNAct fuse_{nullptr};
  BevEncoder bev_encoder_{nullptr};
  ChannelToHeightHead head_{nullptr};
  torch::nn::Linear image_aux_{nullptr}, lidar_aux_{nullptr};
  PointPainter painter_{nullptr};
};

/// Registers "humanoidocc" (display name HumanoidOcc) with the model registry; create_model calls it.
void register_humanoidocc();

}  // namespace hocc::models
