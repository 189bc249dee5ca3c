// The LSS camera branch shared by the camera baselines (models.md section 3): image ResNet + FPN,
// a 1x1 depth / context head, the lift of every feature pixel's ray at each distance bin into the
// ego frame and the voxel pooling into a BEV plane with the Z axis collapsed (or into a volume,
// lss_pool_3d); in training, the
// BEVDepth-style depth loss against the LiDAR (section 3.5, models/depth_supervision.h).
//
// Rays come from the one core camera model (distortion-aware: every feature pixel's ray through
// the rational / Kannala-Brandt model, valid beyond 90 degrees off-axis) or from its pinhole part
// (`projection: pinhole`, the ablation). Depth bins are distances along the unit ray (not the
// optical-axis Z of the pinhole BEVDet), so that wide-angle pixels near or past 90 degrees keep
// their geometry.
//
// Config keys (read by LssCameraConfig::from_config from the model's `network` section):
//   projection: distortion_aware | pinhole      image_size: [W, H]
//   image_backbone: ResNetConfig (required)     fpn: FPNConfig (its finest output is lifted)
//   depth: {min_m, max_m, bins, loss_weight,    distance range along the ray (metres), number of
//           target, ray_input}                  bins D, weight of the depth loss (0 = off), its
//                                               target: lidar (BEVDepth: the cells LiDAR points
//                                               fall in) or occupancy (every cell, from the
//                                               ground truth's first occupied voxel on its ray);
//                                               ray_input (default false): the depth net (and the
//                                               depth encoder) also read each feature pixel's unit
//                                               ray in the ego frame, 3 channels (CAM-Convs' idea:
//                                               a convolution cannot tell where in the image it is,
//                                               and on a fixed rig the ray's elevation gives the
//                                               floor's distance); lidar_oracle (default false;
//                                               a diagnostic, not a camera-only model): every
//                                               cell lifts its context at the bin of the nearest
//                                               LiDAR point that falls in it, one-hot, and cells
//                                               without a point lift nothing (training and
//                                               inference)
//   context_channels (C)
//   depth_encoder: {channels, convs (1..16)}     optional Conv3x3-BN-ReLU blocks before the 1x1
//                                               depth / context conv (BEVFusion's DepthLSS: 2 x 256)
//   depth_net: {type: conv | cm, ...}            conv (default): the 1x1 conv to D + C; cm: BEVDepth's
//                                               camera-aware CM_DepthNet (baselines/depth_net.h; not
//                                               with depth_encoder)
//   image_semantic_aux (w >= 0), aux_points      training only: w x the cross-entropy of a linear
//                                               classifier on the context features (what is lifted)
//                                               where the annotated LiDAR points project
//                                               (models/point_label_loss.h); 0 = off
#pragma once

#include <string>
#include <vector>

#include "baselines/depth_net.h"
#include "models/backbone.h"
#include "models/geometry.h"
#include "models/model.h"

namespace hocc::baselines {

struct LssCameraConfig {
  models::ProjectionMode projection = models::ProjectionMode::kDistortionAware;
  int64_t image_w = 704, image_h = 256;
  models::ResNetConfig backbone;
  models::FPNConfig fpn;
  double depth_min_m = 0.3, depth_max_m = 10.3;
  int64_t depth_bins = 50;
  double depth_loss_weight = 1.0;       ///< BEVDepth's depth BCE (models.md 3.5); 0 = no depth supervision
  bool depth_target_occupancy = false;  ///< depth.target: occupancy (FrameBatch::labels), not LiDAR points
  bool depth_ray_input = false;         ///< depth.ray_input: the ego-frame rays as 3 more input channels
  bool depth_oracle = false;            ///< depth.lidar_oracle: the sweep's depth replaces the softmax
  int64_t context_channels = 64;
  int64_t encoder_channels = 0, encoder_convs = 0;  ///< depth_encoder; 0 convs = the 1x1 conv alone
  DepthNetConfig depth_net;                         ///< the plain 1x1 conv unless depth_net.cm
  double image_semantic_aux = 0;                    ///< weight of the point-label loss on the context; 0 = off
  int64_t aux_points = 4096;                        ///< labelled points per frame that loss uses
  /// Reads the keys above from `node`; `depth_loss_weight` is the default of depth.loss_weight.
  static LssCameraConfig from_config(const ConfigNode& node, double depth_loss_weight);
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

/// The frustum's unit rays rotated into the ego frame (T_ego_from_cam [B, N, 4, 4]; no BEV
/// augmentation: a ray's elevation is what matters), as image channels [B N, 3, fH, fW] float
/// (x, y, z; 0 where a pixel has no ray). The depth net's input with depth.ray_input.
torch::Tensor ego_ray_channels(const Frustum& frustum, const torch::Tensor& T_ego_from_cam, int64_t fH, int64_t fW);

/// LSS voxel pooling (models.md 3.4, the index_add variant) into nz height slabs of equal
/// thickness (z_max_m - z_min_m) / nz:
///   depth      [BN, D, fH, fW] probabilities      context [BN, C, fH, fW]
///   points_ego [B, N, D, fH * fW, 3] ego-frame points of each (bin, pixel), metres
///   valid      [B, N, fH * fW] pixels with a ray
/// Sums depth * context of every point inside the grid's x / y range and z in [z_min_m, z_max_m)
/// into its voxel. Returns [B, C, nz, X, Y] (the models/common.h volume layout).
torch::Tensor lss_pool_3d(const torch::Tensor& depth, const torch::Tensor& context, const torch::Tensor& points_ego,
                          const torch::Tensor& valid, const models::BevGrid& bev, double z_min_m, double z_max_m,
                          int64_t nz);

/// The same pooling with the Z axis collapsed (lss_pool_3d with one slab): [B, C, X, Y].
torch::Tensor lss_pool(const torch::Tensor& depth, const torch::Tensor& context, const torch::Tensor& points_ego,
                       const torch::Tensor& valid, const models::BevGrid& bev, double z_min_m, double z_max_m);

/// The camera branch. Its modules are registered on the owning model as "image_backbone",
/// "image_neck", ["depth_encoder",] "depth_net" (the 1x1 Conv2d, or the CmDepthNet with
/// depth_net.cm; block names of model-info and tensor names of checkpoints) and the bin centres as
/// the buffer "depth_bins".
class LssCamera {
 public:
  LssCamera() = default;
  /// `num_classes`: label ids 0..K-1 (image_semantic_aux's classifier).
  LssCamera(torch::nn::Module& owner, const LssCameraConfig& cfg, int64_t num_classes);

  struct Output {
    torch::Tensor bev;  ///< [B, C, X, Y] pooled context on the given BEV grid
    /// Weighted training-only losses of the branch (depth, image semantics), or undefined
    /// (inference, no points, weights 0).
    torch::Tensor aux_loss;
  };
  /// The camera branch up to the pooling: what forward() pools, for models that use the depth
  /// distribution and context features themselves (FB-OCC's depth-aware backward projection).
  struct Lifted {
    torch::Tensor depth;       ///< [BN, D, fH, fW] softmax over the distance bins (image order b-major)
    torch::Tensor context;     ///< [BN, C, fH, fW] context features
    torch::Tensor points_ego;  ///< [B, N, D, fH * fW, 3] double: each (bin, pixel) in the (augmented) ego frame, m
    torch::Tensor valid;       ///< [B, N, fH * fW] bool: pixels with a ray
    torch::Tensor aux_loss;    ///< as in Output
  };
  /// Images -> depth, context and lifted points (and the depth loss under the conditions of forward()).
  Lifted lift(const models::FrameBatch& in, bool training, const std::string& who);
  /// The batch's images [B, N, 3, image_h, image_w] -> BEV features on `bev` from the points with
  /// z in [z_min_m, z_max_m) (ego frame, metres, after lidar_aug). With `training`, LiDAR points
  /// in the batch (or, with depth.target occupancy, labels) and a positive loss weight, also the
  /// depth loss, and with point labels and image_semantic_aux the semantic loss. `who` names the
  /// model in errors.
  Output forward(const models::FrameBatch& in, const models::BevGrid& bev, double z_min_m, double z_max_m,
                 bool training, const std::string& who);
  std::vector<std::string> block_names() const;
  const LssCameraConfig& config() const { return cfg_; }
  /// The grid and ids of FrameBatch::labels (the model's output grid), for depth.target occupancy.
  void set_label_grid(const GridSpec& grid, int64_t free_id, int64_t ignore_id) {
    label_grid_ = grid;
    free_id_ = free_id;
    ignore_id_ = ignore_id;
  }
  /// Bin centres [D] double, metres along the unit ray: min_m + k (max_m - min_m) / D.
  const torch::Tensor& bins() const { return bins_; }

 private:
  LssCameraConfig cfg_;
  torch::Tensor bins_;  ///< [D] double, bin centres along the ray (buffer of the owner)
  models::ResNet backbone_{nullptr};
  models::FPN fpn_{nullptr};
  torch::nn::Sequential depth_encoder_{nullptr};
  torch::nn::Conv2d depth_net_{nullptr};  ///< one of these two
  CmDepthNet cm_depth_net_{nullptr};
  torch::nn::Linear semantic_aux_{nullptr};  ///< image_semantic_aux's classifier (training only)
  GridSpec label_grid_;
  int64_t free_id_ = 0, ignore_id_ = 255;
};

/// The BEV plane of `grid` at `stride` dataset voxels per cell (same origin, cells of stride x
/// voxel_m metres; X and Y divisible by stride).
models::BevGrid bev_grid_at(const GridSpec& grid, int64_t stride);

/// The shell shared by the LSS baselines (BEVDet, BEVFusion, FB-OCC): name, sensors, output grid,
/// input image size, the camera branch (registered first, so its tensors and blocks lead), the
/// temporal queue and the block list; each model adds its own layers and forward.
class LssBaseline : public models::OccupancyModel {
 public:
  void reset_history() override { history_.reset(); }
  void set_history_enabled(bool on) override { history_.set_enabled(on); }
  /// The dataset grid at output_stride x its voxel (ego frame, metres).
  GridSpec output_grid() const override;
  int64_t output_stride() const override { return output_stride_; }
  std::pair<int64_t, int64_t> image_size() const override {
    return {camera_.config().image_w, camera_.config().image_h};
  }
  std::vector<std::string> blocks() const override { return blocks_; }
  std::string name() const override { return name_; }
  std::string modality() const override { return modality_; }

 protected:
  /// `history_grid`: the plane on which the past_frames queue warps its features (ego frame).
  LssBaseline(std::string name, std::string modality, const models::ModelContext& ctx, int64_t output_stride,
              const LssCameraConfig& camera, int64_t past_frames, const models::BevGrid& history_grid);

  models::ModelContext ctx_;
  models::HistoryQueue history_;
  LssCamera camera_;
  std::vector<std::string> blocks_;  ///< the camera branch's, then each model appends its own

 private:
  std::string name_, modality_;
  int64_t output_stride_;
};

}  // namespace hocc::baselines
