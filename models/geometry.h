// Geometry in torch: projection of ego-frame points into the cameras (models.md section 2, the
// same math as hocc::CameraModel::project in core/camera.h) and the planar warp of past BEV
// features into the current ego frame (section 4) with the history queue of temporal fusion.
#pragma once

#include <vector>

#include "core/camera.h"
#include "models/common.h"

namespace hocc::models {

enum class ProjectionMode {
  kDistortionAware,  ///< the camera's own model (pinhole, rational or Kannala-Brandt) + max_theta_rad
  kPinhole,          ///< fx, fy, cx, cy only, distortion ignored (the report's ablation)
};
ProjectionMode parse_projection_mode(const std::string& name, const std::string& where);

/// Pixel map of the network input image of one camera: [u_in, v_in, 1]^T = A [u, v, 1]^T where
/// (u, v) are pixels of the camera's full-resolution image (core/camera.h convention, pixel
/// centres at integers). This is the resize from (width, height) to (W_in, H_in) keeping the
/// image extent: u_in = s_x (u + 0.5) - 0.5.
torch::Tensor resize_aug(const CameraModel& cam, int64_t W_in, int64_t H_in);  ///< [3, 3] double

struct CameraProjection {
  torch::Tensor uv;     ///< [B, N, Q, 2] double, pixels of the network input image
  torch::Tensor loc;    ///< [B, N, Q, 2] float, ((u+0.5)/W_in, (v+0.5)/H_in): grid = 2 loc - 1 for
                        ///  grid_sample(align_corners=false); -1 where invalid
  torch::Tensor valid;  ///< [B, N, Q] bool: in front (Z > 1e-9 |p|), within max_theta_rad
                        ///  (distortion-aware mode), and inside the input image (0 < loc < 1)
  torch::Tensor depth;  ///< [B, N, Q] double, Z in the camera frame, metres
};

/// Projects ego-frame points into N cameras.
///   points_ego      [B, Q, 3] (any float type), ego frame, metres (already mapped back through
///                   the inverse LiDAR augmentation when there is one: InverseAug, section 7)
///   cams            N camera models (intrinsics at their full resolution)
///   T_ego_from_cam  [B, N, 4, 4], camera (OpenCV optical frame) -> ego
///   img_aug         [B, N, 3, 3] full-resolution pixels -> input pixels (resize_aug and any crop /
///                   flip), or undefined for the plain resize to (W_in, H_in)
CameraProjection project_to_cameras(const torch::Tensor& points_ego, const std::vector<CameraModel>& cams,
                                    const torch::Tensor& T_ego_from_cam, const torch::Tensor& img_aug, int64_t W_in,
                                    int64_t H_in, ProjectionMode mode);

/// Maps points of the augmented ego frame back to the true ego frame (InverseAug, section 7):
///   points_aug [B, Q, 3] (any float type), metres; lidar_aug [B, 4, 4] augmented <- true ego, or
///   undefined (then the points are returned unchanged).
/// Returns [B, Q, 3] double (unchanged points keep their dtype).
torch::Tensor unaugment_points(const torch::Tensor& points_aug, const torch::Tensor& lidar_aug);

/// A BEV plane: nx x ny square cells of cell_m metres from (x_min, y_min), ego frame; layout
/// [B, C, X, Y] (models/common.h).
struct BevGrid {
  double x_min = -10, y_min = -10, cell_m = 0.1;
  int64_t nx = 200, ny = 200;
  /// Cell centres [nx * ny, 2] (x, y) in metres, flattened x-major (i * ny + j).
  torch::Tensor cell_centers() const;
};

/// Bilinearly samples past features at the current cells' positions in the past ego frame.
///   feat_prev        [B, C, X, Y] in the past ego frame
///   T_prev_from_cur  [B, 4, 4]: current ego -> past ego, i.e. inv(T_world_from_prev) T_world_from_cur
/// Returns [B, C, X, Y] in the current frame; cells that come from outside the past grid are 0.
/// Planar: the current cell centre at z = 0 is transformed and its z is dropped.
torch::Tensor warp_bev(const torch::Tensor& feat_prev, const torch::Tensor& T_prev_from_cur, const BevGrid& grid);

/// Streaming temporal fusion (BEVDet4D-style, section 1 "Time"): keeps the last K fused BEV
/// features (detached) with their poses; each forward warps them into the current frame and
/// concatenates [current, t-1, ..., t-K] on channels. Where a sample has no history yet (first
/// frame of a sequence, after reset(), or while history is disabled) the current feature stands
/// in for the missing past frames, as BEVDet4D does.
class HistoryQueue {
 public:
  HistoryQueue(int64_t num_past, BevGrid grid) : num_past_(num_past), grid_(grid) {}
  /// feat [B, C, X, Y]; T_world_from_ego [B, 4, 4] (odometry pose of this frame); sequence_start
  /// [B] bool or undefined (= all false). Returns [B, C * (1 + K), X, Y].
  torch::Tensor fuse(const torch::Tensor& feat, const torch::Tensor& T_world_from_ego,
                     const torch::Tensor& sequence_start);
  void reset() {
    feats_.clear();
    poses_.clear();
  }
  /// Temporal fusion off (e.g. the first training epoch): every frame behaves as a sequence start.
  void set_enabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }
  int64_t num_past() const { return num_past_; }
  int64_t size() const { return int64_t(feats_.size()); }

 private:
  int64_t num_past_;
  BevGrid grid_;
  bool enabled_ = true;
  std::vector<torch::Tensor> feats_;  ///< [0] = most recent past frame
  std::vector<torch::Tensor> poses_;
};

}  // namespace hocc::models
