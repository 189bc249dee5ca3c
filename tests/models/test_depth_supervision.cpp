// BEVDepth-style depth targets and loss (models/depth_supervision.h): a point placed on a frustum
// sample's ray at a known distance gets that cell and bin, the nearest of two points wins, points
// outside the bins or behind the camera give no target, the LiDAR augmentation is undone, and the
// loss equals the hand-computed binary cross-entropy.
#include <gtest/gtest.h>

#include "models/depth_supervision.h"
#include "test_util.h"

namespace hocc::models {
namespace {

constexpr int64_t kW = 64, kH = 48, kFW = 8, kFH = 6;

// Ego point at `dist` metres along the ray of frustum sample (i, j) of camera n.
torch::Tensor point_on_sample(const CameraModel& cam, const Transform& T, int64_t i, int64_t j, double dist) {
  const torch::Tensor A = resize_aug(cam, kW, kH);
  const double u_in = double(j) * double(kW - 1) / double(kFW - 1), v_in = double(i) * double(kH - 1) / double(kFH - 1);
  const double u = (u_in - A[0][2].item<double>()) / A[0][0].item<double>();
  const double v = (v_in - A[1][2].item<double>()) / A[1][1].item<double>();
  Eigen::Vector3d ray;
  EXPECT_TRUE(cam.unproject(Eigen::Vector2d(u, v), &ray));
  const Eigen::Vector3d p = T * (dist * ray.normalized());
  return torch::tensor({float(p.x()), float(p.y()), float(p.z()), 0.5f}).view({1, 4});
}

torch::Tensor stack_T(const std::vector<Transform>& T) {
  std::vector<torch::Tensor> m;
  for (const auto& t : T) {
    torch::Tensor x = torch::empty({4, 4}, torch::kDouble);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) x[r][c] = t.matrix()(r, c);
    m.push_back(x);
  }
  return torch::stack(m).unsqueeze(0);
}

TEST(DepthSupervision, PointsLandInTheirCellAndBin) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(2, 320, 240, &cams, &T);
  const DepthBins bins{0.5, 0.25, 8};  // centres 0.5 .. 2.25 m
  // Camera 0: cell (2, 3) at 1.40 m (bin 4, the nearest centre: 3.6 bins from the first) and at
  // 1.74 m behind it (the nearer wins); cell (4, 6) at 5 m (beyond the bins: no target).
  // Camera 1: cell (1, 1) at 0.55 m (bin 0).
  torch::Tensor pts =
      torch::cat({point_on_sample(cams[0], T[0], 2, 3, 1.74), point_on_sample(cams[0], T[0], 2, 3, 1.40),
                  point_on_sample(cams[0], T[0], 4, 6, 5.0), point_on_sample(cams[1], T[1], 1, 1, 0.55)});
  const torch::Tensor Tt = stack_T(T);
  const torch::Tensor t =
      lidar_depth_bins({pts}, {}, cams, Tt, {}, kW, kH, kFW, kFH, bins, ProjectionMode::kDistortionAware);
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{2, kFH, kFW}));
  EXPECT_EQ(t[0][2][3].item<int64_t>(), 5);
  EXPECT_EQ(t[1][1][1].item<int64_t>(), 1);
  EXPECT_EQ(t.gt(0).sum().item<int64_t>(), 2) << t;

  // The same points given in an augmented ego frame (yaw 0.3 rad, shift) with the augmentation.
  Transform aug = Transform::Identity();
  aug.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  aug.translation() = Eigen::Vector3d(0.2, -0.1, 0.05);
  const torch::Tensor A = stack_T({aug})[0][0];
  torch::Tensor moved = pts.clone();
  moved.slice(1, 0, 3) = (torch::matmul(pts.slice(1, 0, 3).to(torch::kDouble), A.slice(0, 0, 3).slice(1, 0, 3).t()) +
                          A.slice(0, 0, 3).select(1, 3))
                             .to(torch::kFloat);
  EXPECT_TRUE(torch::equal(
      lidar_depth_bins({moved}, A.unsqueeze(0), cams, Tt, {}, kW, kH, kFW, kFH, bins, ProjectionMode::kDistortionAware),
      t));
  // No points: no targets.
  EXPECT_EQ(lidar_depth_bins({torch::zeros({0, 4})}, {}, cams, Tt, {}, kW, kH, kFW, kFH, bins,
                             ProjectionMode::kDistortionAware)
                .sum()
                .item<int64_t>(),
            0);
}

TEST(DepthSupervision, LossIsTheBinaryCrossEntropyOverCellsWithAPoint) {
  torch::manual_seed(3);
  torch::Tensor logits = torch::randn({2, 4, 2, 3}, torch::requires_grad());
  torch::Tensor prob = torch::softmax(logits, 1);
  torch::Tensor target = torch::zeros({2, 2, 3}, torch::kLong);
  target[0][1][2] = 2;  // bin 1
  target[1][0][0] = 4;  // bin 3
  double want = 0;
  for (auto [b, i, j, k] : {std::array<int64_t, 4>{0, 1, 2, 1}, std::array<int64_t, 4>{1, 0, 0, 3}})
    for (int64_t d = 0; d < 4; ++d) {
      const double p = prob[b][d][i][j].item<double>();
      want -= d == k ? std::log(p) : std::log(1 - p);
    }
  const torch::Tensor loss = depth_bce_loss(prob, target);
  EXPECT_NEAR(loss.item<double>(), want / 2, 1e-5);
  loss.backward();
  EXPECT_GT(logits.grad().abs().sum().item<double>(), 0);
  // Background-only cells: zero, still differentiable.
  torch::Tensor z = depth_bce_loss(prob, torch::zeros({2, 2, 3}, torch::kLong));
  EXPECT_EQ(z.item<double>(), 0.0);
  EXPECT_TRUE(z.requires_grad());
}

}  // namespace
}  // namespace hocc::models

namespace hocc::models {
namespace {

// Four cell rays from (0.025, 0.025, 0.025) (so that no sample lies on a voxel face) on a
// 2.5 x 2 x 0.5 m grid at 0.1 m (ids: 0 free, 3 wall, 255 ignore): +x meets a wall at x = 1.1 .. 1.2,
// +y leaves the grid through free space, -x meets an ignored voxel before a wall, -y has no ray.
TEST(DepthSupervision, OccupancyTargetIsTheFirstOccupiedVoxelOnTheRay) {
  using torch::indexing::Slice;
  const GridSpec g = GridSpec::from_range(Eigen::Vector3d(-1, -1, -0.2), Eigen::Vector3d(1.5, 1, 0.3), 0.1);
  torch::Tensor labels = torch::zeros({1, g.dims.x(), g.dims.y(), g.dims.z()}, torch::kLong);
  labels.index_put_({0, 21, Slice(), Slice()}, 3);  // x in [1.1, 1.2)
  labels.index_put_({0, 0, Slice(), Slice()}, 3);   // x in [-1.0, -0.9)
  labels.index_put_({0, 4, 10, 2}, 255);            // the voxel of (-0.55, 0.025, 0.025)
  const double dirs[4][3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  auto lifted = [&](const DepthBins& bins) {
    torch::Tensor pts = torch::zeros({1, 1, bins.bins, 4, 3}, torch::kDouble);
    for (int64_t k = 0; k < bins.bins; ++k)
      for (int64_t c = 0; c < 4; ++c) {
        const double d = bins.min_m + double(k) * bins.step_m;
        for (int a = 0; a < 3; ++a) pts[0][0][k][c][a] = 0.025 + d * dirs[c][a];
      }
    return pts;
  };
  const DepthBins bins{0.3, 0.5, 4};  // centres 0.3, 0.8, 1.3, 1.8 m
  const torch::Tensor valid = torch::tensor({true, true, true, false}).view({1, 1, 4});
  const torch::Tensor t = occupancy_depth_bins(labels, g, 0, 255, lifted(bins), valid, 2, 2, bins);
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{1, 2, 2}));
  EXPECT_EQ(t[0][0][0].item<int64_t>(), 2 + 1);  // the wall 1.1 m away: bin 2 (1.3 m)
  EXPECT_EQ(t[0][0][1].item<int64_t>(), 0);      // through free space out of the grid
  EXPECT_EQ(t[0][1][0].item<int64_t>(), 0);      // the ignored voxel hides the wall behind it
  EXPECT_EQ(t[0][1][1].item<int64_t>(), 0);      // no ray
  // Without the ignored voxel, -x meets its wall 0.95 m away: bin 1 (0.8 m).
  labels.index_put_({0, 4, 10, 2}, 0);
  EXPECT_EQ(occupancy_depth_bins(labels, g, 0, 255, lifted(bins), valid, 2, 2, bins)[0][1][0].item<int64_t>(), 1 + 1);
  // Bins that reach only 1.0 m (centres 0.3 .. 0.9): the +x wall is too far for a target.
  const DepthBins near{0.3, 0.2, 4};
  EXPECT_EQ(occupancy_depth_bins(labels, g, 0, 255, lifted(near), valid, 2, 2, near)[0][0][0].item<int64_t>(), 0);
}

}  // namespace
}  // namespace hocc::models
