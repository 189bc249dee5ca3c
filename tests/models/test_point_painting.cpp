// Painted sweep voxels: the sweep's voxels (index order, means, majority labels), that the scores
// land on their own voxels of the logits, that the painter reads the pixel that sees a voxel,
// and that its loss trains it.
#include <gtest/gtest.h>

#include "core/error.h"
#include "models/point_painting.h"
#include "test_util.h"

namespace hocc::models {
namespace {

GridSpec small_grid() {  // 4 x 4 x 2 voxels of 1 m from (-2, -2, -1)
  return GridSpec::from_range(Eigen::Vector3d(-2, -2, -1), Eigen::Vector3d(2, 2, 1), 1.0, "test grid");
}

TEST(PointPainting, SweepVoxelsAreOrderedWithMeansAndMajorityLabels) {
  const GridSpec g = small_grid();
  // Voxel (3, 0, 1): three points, labels 2, 2, 5; voxel (0, 1, 0): labels free and unlabelled;
  // voxel (0, 0, 0): a 3 / 4 tie; one point outside the grid.
  torch::Tensor p = torch::tensor({{1.2f, -1.5f, 0.5f, 0.2f},
                                   {1.4f, -1.1f, 0.7f, 0.4f},
                                   {1.9f, -1.9f, 0.3f, 0.6f},
                                   {-1.5f, -0.5f, -0.5f, 1.0f},
                                   {-1.5f, -0.5f, -0.5f, 0.0f},
                                   {-1.5f, -1.5f, -0.5f, 0.0f},
                                   {-1.5f, -1.5f, -0.5f, 0.0f},
                                   {5.0f, 0.0f, 0.0f, 0.0f}});
  torch::Tensor lab = torch::tensor({2, 2, 5, 0, 255, 4, 3, 1}, torch::kInt).to(torch::kUInt8);
  const SweepVoxels v = sweep_voxels(p, lab, g, 6, /*free*/ 0, /*ignore*/ 255);
  // Flat index (i * Y + j) * Z + k with Y = 4, Z = 2: (0,0,0) = 0, (0,1,0) = 2, (3,0,1) = 25.
  EXPECT_TRUE(torch::equal(v.index, torch::tensor({0, 2, 25}, torch::kLong))) << v.index;
  EXPECT_TRUE(torch::equal(v.label, torch::tensor({3, -1, 2}, torch::kLong))) << v.label;
  EXPECT_NEAR(v.mean[2][0].item<double>(), 1.5, 1e-6);
  EXPECT_NEAR(v.mean[2][3].item<double>(), 0.4, 1e-6);
  EXPECT_NEAR(v.mean[1][3].item<double>(), 0.5, 1e-6);
  EXPECT_FALSE(sweep_voxels(p, torch::Tensor(), g, 6, 0, 255).label.defined());
  EXPECT_THROW(sweep_voxels(torch::zeros({3, 3}), torch::Tensor(), g, 6, 0, 255), InputError);
}

TEST(PointPainting, ScoresLandOnTheirVoxels) {
  const GridSpec g = small_grid();
  torch::Tensor p = torch::tensor({{1.5f, -1.5f, 0.5f, 0.f}, {-1.5f, 0.5f, -0.5f, 0.f}});
  const SweepVoxels v = sweep_voxels(p, torch::Tensor(), g, 3, 0, 255);  // (3,0,1) and (0,2,0)
  torch::Tensor logits = torch::zeros({1, 3, 4, 4, 2}, torch::requires_grad());
  torch::Tensor s = torch::tensor({{1.f, 2.f, 3.f}, {4.f, 5.f, 6.f}}, torch::requires_grad());
  const torch::Tensor out = add_voxel_scores(logits, {v}, {s});
  // Flat (0, 2, 0) = 4 sorts before (3, 0, 1) = 25: the first score row is (0, 2, 0)'s.
  EXPECT_EQ(out[0][2][0][2][0].item<float>(), 3.f);
  EXPECT_EQ(out[0][0][3][0][1].item<float>(), 4.f);
  EXPECT_EQ(out.abs().sum().item<float>(), 21.f);
  out.sum().backward();
  EXPECT_TRUE(torch::equal(s.grad(), torch::ones({2, 3})));
}

TEST(PointPainting, LossTrainsThePainterToReadTheImage) {
  // One forward pinhole camera; the image is red on its left half and blue on its right half; a
  // voxel left of the camera (+y) is class 1, right of it class 2, behind it unlabelled for the
  // camera (it sees nothing: its score comes from height / intensity alone).
  torch::manual_seed(0);
  const int64_t K = 3, W = 32, H = 24;
  std::vector<CameraModel> cams{testing::make_camera(CameraModel::Type::kPinhole, W, H)};
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = testing::ring_extrinsic(0.0).matrix();
  const torch::Tensor T = torch::from_blob(m.data(), {4, 4}, torch::kDouble).clone().view({1, 1, 4, 4});
  torch::Tensor img = torch::zeros({1, 3, H, W});
  img.index_put_({0, 0, torch::indexing::Slice(), torch::indexing::Slice(0, W / 2)}, 1.0);
  img.index_put_({0, 2, torch::indexing::Slice(), torch::indexing::Slice(W / 2, W)}, 1.0);
  const torch::Tensor feats = torch::zeros({1, 4, 3, 4});
  const GridSpec g = GridSpec::from_range(Eigen::Vector3d(-8, -8, -1), Eigen::Vector3d(8, 8, 1), 0.5, "test grid");
  std::vector<torch::Tensor> pts, labs;
  for (int k = 0; k < 6; ++k) {  // same height and intensity: only the image tells them apart
    pts.push_back(torch::tensor({{4.0f + 0.5f * k, 1.5f, 0.2f, 0.5f}, {4.0f + 0.5f * k, -1.5f, 0.2f, 0.5f}}));
    labs.push_back(torch::tensor({1, 2}, torch::kInt).to(torch::kUInt8));
  }
  PaintingConfig cfg;
  cfg.local_channels = 4;
  cfg.hidden = 16;
  PointPainter painter(4, K, cfg);
  torch::optim::Adam opt(painter->parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0;
  for (int it = 0; it < 150; ++it) {
    const size_t s = size_t(it % 6);
    const SweepVoxels v = sweep_voxels(pts[s], labs[s], g, K, 0, 255);
    const auto scores =
        painter->forward(img, feats, {v}, torch::Tensor(), cams, T, torch::Tensor(), W, H, ProjectionMode::kPinhole);
    const torch::Tensor loss = voxel_score_loss({v}, scores);
    if (it == 0) first = loss.item<double>();
    last = loss.item<double>();
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  EXPECT_GT(first, 0.5);
  EXPECT_LT(last, 0.05) << "the painter did not learn to read the image colour";
  // No voxel: an empty score table, a zero loss with a graph.
  const SweepVoxels none = sweep_voxels(torch::zeros({0, 4}), torch::zeros({0}, torch::kUInt8), g, K, 0, 255);
  const auto sc =
      painter->forward(img, feats, {none}, torch::Tensor(), cams, T, torch::Tensor(), W, H, ProjectionMode::kPinhole);
  ASSERT_EQ(sc[0].size(0), 0);
  const torch::Tensor z = voxel_score_loss({none}, sc);
  EXPECT_EQ(z.item<double>(), 0.0);
  EXPECT_TRUE(z.requires_grad());
}

}  // namespace
}  // namespace hocc::models
