// PointPillars LiDAR branch (models.md section 5): hard pillar voxelisation, the 9-feature
// decoration (non-legacy form), the pillar feature net (Linear + BN1d + ReLU + max over points),
// the scatter to a BEV pseudo-image, and the SECOND backbone + SECONDFPN neck.
//
// Frames: points are in the ego frame (after any LiDAR augmentation), metres. BEV layout
// [B, C, X, Y] with cell (i, j) covering x in [x_min + i vx, x_min + (i+1) vx), likewise y.
#pragma once

#include "core/grid.h"
#include "models/common.h"

namespace hocc::models {

struct PillarGrid {
  double x_min = -10, y_min = -10, z_min = -1.5;  ///< metres, ego frame
  double x_max = 10, y_max = 10, z_max = 0.9;
  double pillar_m = 0.1;        ///< pillar edge (square pillars)
  int64_t nx = 200, ny = 200;   ///< cells along x, y
  int64_t max_points = 32;      ///< points kept per pillar (first in input order)
  int64_t max_pillars = 30000;  ///< pillars kept per sample (first in input order)
};

/// Pillars of one batch, concatenated over samples.
struct Pillars {
  torch::Tensor points;      ///< [P, M, 4] float (x, y, z, intensity), zero-padded beyond num_points
  torch::Tensor num_points;  ///< [P] int64, 1..M
  torch::Tensor coords;      ///< [P, 3] int64 (b, ix, iy)
};

/// Hard voxelisation (mmcv Voxelization semantics): points outside the x/y/z range are dropped; a
/// pillar keeps its first `max_points` points in input order; at most `max_pillars` pillars per
/// sample, in order of first appearance. points[b]: [P_b, >= 4] float (x, y, z, intensity, ...).
Pillars voxelize(const std::vector<torch::Tensor>& points, const PillarGrid& grid);

/// The sweep voxelised on an occupancy grid: [B, C, Z, X, Y] float (the layout of
/// ChannelToHeightHead's volume). Channel 0 is 1 where at least one point of sample b falls in
/// voxel (i, j, k), else 0; with `with_intensity`, channel 1 is the mean intensity (0..1) of those
/// points (0 where there are none). points[b]: [P_b, >= 4] float, ego frame, metres; points
/// outside the grid are dropped. Gives the head the sweep's geometry at the output resolution,
/// which the pillars' max over points cannot keep (a pillar holds one vector for its column).
torch::Tensor lidar_occupancy(const std::vector<torch::Tensor>& points, const GridSpec& grid,
                              bool with_intensity = false);

/// 9-D decoration [x, y, z, r, x - mean_x, y - mean_y, z - mean_z, x - pillar_cx, y - pillar_cy],
/// padded rows re-zeroed. Returns [P, M, 9].
torch::Tensor decorate(const Pillars& p, const PillarGrid& grid);

/// Single PFN layer: Linear(9 -> C, no bias) + BatchNorm1d(eps 1e-3, momentum 0.01) over all P*M
/// rows + ReLU + max over M. Padded rows enter the max as ReLU(BN(0)), as in the reference.
struct PillarFeatureNetImpl : torch::nn::Module {
  explicit PillarFeatureNetImpl(int64_t out_channels);
  /// feats [P, M, 9] -> [P, C]
  torch::Tensor forward(const torch::Tensor& feats);
  torch::nn::Linear linear{nullptr};
  torch::nn::BatchNorm1d bn{nullptr};
};
TORCH_MODULE(PillarFeatureNet);

/// Scatters pillar features [P, C] at coords (b, ix, iy) into a zero canvas [B, C, nx, ny].
torch::Tensor scatter_pillars(const torch::Tensor& feats, const torch::Tensor& coords, int64_t batch, int64_t nx,
                              int64_t ny);

struct SecondConfig {
  std::vector<int64_t> channels{64, 128, 256};
  std::vector<int64_t> layers{3, 5, 5};  ///< extra 3x3 convs after each stage's strided conv
  std::vector<int64_t> strides{1, 2, 2};
  std::vector<int64_t> up_strides{1, 2, 4};  ///< SECONDFPN deconv stride per level (total stride 1)
  int64_t up_channels = 128;
  static SecondConfig from_config(const ConfigNode& node);
};

/// SECOND (stage = strided Conv3x3-BN-ReLU + n Conv3x3-BN-ReLU, BN eps 1e-3) + SECONDFPN (per
/// level ConvTranspose(k = s, stride s) + BN + ReLU, concatenated).
struct SecondImpl : torch::nn::Module {
  SecondImpl(int64_t in_channels, const SecondConfig& cfg);
  /// x [B, in, X, Y] -> [B, up_channels * levels, X * s_up / s_tot, ...] (= X, Y with the defaults)
  torch::Tensor forward(const torch::Tensor& x);
  int64_t out_channels() const { return cfg.up_channels * int64_t(cfg.channels.size()); }
  SecondConfig cfg;
  std::vector<torch::nn::Sequential> stages;
  std::vector<torch::nn::ConvTranspose2d> ups;
  std::vector<torch::nn::BatchNorm2d> up_bns;
};
TORCH_MODULE(Second);

}  // namespace hocc::models
