// BEVDet4D-style camera-only occupancy baseline (models.md sections 3, 4, 10, 11, 13.4): image
// ResNet + FPN, a 1x1 depth / context head, the LSS view transformer (a depth distribution over
// distance bins per feature pixel, lifted along each pixel's ray and pooled into the BEV plane with
// the Z axis collapsed), the BEVDet4D temporal queue, the BEV encoder and the channel-to-height
// head shared with HumanoidOcc.
//
// Rays come from the one core camera model (distortion-aware: every feature pixel's ray through
// the rational / Kannala-Brandt model, valid beyond 90 degrees off-axis) or from its pinhole part
// (`projection: pinhole`, the ablation). Depth bins are distances along the unit ray (not the
// optical-axis Z of the pinhole BEVDet), so that wide-angle pixels near or past 90 degrees keep
// their geometry.
//
// Depth supervision (BEVDepth, section 3.5; the report's BEVDet-Depth): in training, the LiDAR
// points projected into each camera give every frustum cell its nearest point's distance bin, and
// the depth softmax is trained on it with a binary cross-entropy (models/depth_supervision.h)
// weighted by depth.loss_weight (0 = off). The LiDAR is used for this loss only: inference is
// camera-only.
//
// Not in this version: image and BEV augmentation of the camera branch beyond what FrameBatch carries.
//
// Config keys (configs/models/bevdet_small.yaml):
//   model: bevdet             seed: 0           modality: camera (the only choice)
//   projection: distortion_aware | pinhole
//   past_frames: 0..3         image_size: [W, H]        output_stride: 1 | 2 | 4
//   bev_stride: output_stride x 1 | 2 | 4 (BEV cell; the head upsamples to the output grid)
//   image_backbone: ResNetConfig   fpn: FPNConfig (num_outs 1: the stride-16 level is lifted)
//   depth: {min_m, max_m, bins, loss_weight}   distance range along the ray, metres, number of
//                                  bins D, and the weight of the depth loss (default 1.0, 0 = off)
//   context_channels (C)           bev_encoder: BevEncoderConfig   head: {height_channels, blocks3d}
#pragma once

#include "models/backbone.h"
#include "models/bev.h"
#include "models/geometry.h"
#include "models/model.h"

namespace hocc::baselines {

struct BevDetConfig {
  models::ProjectionMode projection = models::ProjectionMode::kDistortionAware;
  int64_t past_frames = 1;
  int64_t image_w = 704, image_h = 256;
  int64_t output_stride = 1;
  int64_t bev_stride = 1;
  models::ResNetConfig backbone;
  models::FPNConfig fpn;
  double depth_min_m = 0.3, depth_max_m = 10.3;
  int64_t depth_bins = 50;
  double depth_loss_weight = 1.0;  ///< BEVDepth's depth BCE (models.md 3.5); 0 = no depth supervision
  int64_t context_channels = 64;
  models::BevEncoderConfig bev;
  models::OccHeadConfig head;
  static BevDetConfig from_config(const ConfigNode& node, const models::ModelContext& ctx);
};

/// The frustum of one camera set: per feature pixel of each camera, the unit ray in the camera
/// frame (OpenCV optical axes) and whether the camera model gives one there.
struct Frustum {
  torch::Tensor rays;   ///< [B, N, fH * fW, 3] double, unit rays, camera frame
  torch::Tensor valid;  ///< [B, N, fH * fW] bool
};

/// Rays of the feature pixels u_j = linspace(0, W_in - 1, fW)[j], v_i = linspace(0, H_in - 1,
/// fH)[i] of the network input image (models.md 3.2), mapped back to full-resolution pixels
/// through img_aug ([B, N, 3, 3], or the plain resize when undefined) and unprojected by the
/// camera model (or its pinhole part).
Frustum frustum_rays(const std::vector<CameraModel>& cams, const torch::Tensor& img_aug, int64_t B, int64_t W_in,
                     int64_t H_in, int64_t fW, int64_t fH, models::ProjectionMode mode);

/// Lifts every (bin, pixel) to the ego frame: P = t + d_k R ray (models.md 3.3 with the ray of
/// the camera model), then the BEV augmentation lidar_aug ([B, 4, 4] augmented <- true ego, or
/// undefined) forward, as the labels are augmented.
///   rays [B, N, P, 3] unit, camera frame; T_ego_from_cam [B, N, 4, 4]; bins_m [D] metres
/// Returns [B, N, D, P, 3] double, ego frame, metres.
torch::Tensor lift_points(const torch::Tensor& rays, const torch::Tensor& T_ego_from_cam, const torch::Tensor& bins_m,
                          const torch::Tensor& lidar_aug);

/// LSS voxel pooling with the Z axis collapsed (models.md 3.4, the index_add variant):
///   depth      [BN, D, fH, fW] probabilities      context [BN, C, fH, fW]
///   points_ego [B, N, D, fH * fW, 3] ego-frame points of each (bin, pixel), metres
///   valid      [B, N, fH * fW] pixels with a ray
/// Sums depth * context of every point inside the grid's x / y / z range into its BEV cell.
/// Returns [B, C, X, Y] (models/common.h layout).
torch::Tensor lss_pool(const torch::Tensor& depth, const torch::Tensor& context, const torch::Tensor& points_ego,
                       const torch::Tensor& valid, const models::BevGrid& bev, double z_min_m, double z_max_m);

class BevDetImpl : public models::OccupancyModel {
 public:
  BevDetImpl(const BevDetConfig& cfg, const models::ModelContext& ctx);
  models::ModelOutput forward(const models::FrameBatch& batch) override;
  void reset_history() override { history_.reset(); }
  void set_history_enabled(bool on) override { history_.set_enabled(on); }
  GridSpec output_grid() const override;
  int64_t output_stride() const override { return cfg_.output_stride; }
  std::pair<int64_t, int64_t> image_size() const override { return {cfg_.image_w, cfg_.image_h}; }
  std::vector<std::string> blocks() const override { return blocks_; }
  std::string name() const override { return "bevdet"; }
  const models::BevGrid& bev_grid() const { return bev_; }

 private:
  BevDetConfig cfg_;
  models::ModelContext ctx_;
  models::BevGrid bev_;
  std::vector<std::string> blocks_;
  models::HistoryQueue history_;
  torch::Tensor bins_;  ///< [D] double, bin centres along the ray (buffer)
  models::ResNet backbone_{nullptr};
  models::FPN fpn_{nullptr};
  torch::nn::Conv2d depth_net_{nullptr};
  models::BevEncoder bev_encoder_{nullptr};
  models::ChannelToHeightHead head_{nullptr};
};

/// Registers the baselines ("bevdet") with the model registry; idempotent. The runners call it
/// before they build a model from a config.
void register_baselines();

}  // namespace hocc::baselines
