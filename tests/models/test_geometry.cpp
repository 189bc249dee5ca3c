// Camera projection in torch against hocc::CameraModel::project, the BEV warp with known ego
// motions, and the history queue.
#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "models/geometry.h"
#include "models/undistort.h"
#include "test_util.h"

namespace hocc::models {
namespace {

torch::Tensor to_tensor(const Transform& T) {
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> m = T.matrix();
  return torch::from_blob(m.data(), {4, 4}, torch::kDouble).clone();
}

TEST(Projection, MatchesCoreCameraModelForEveryModelType) {
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  testing::make_ring(3, 320, 240, &cams, &T);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-6, 6), Z(-1.5, 1.5);
  const int64_t Q = 2000;
  torch::Tensor P = torch::zeros({1, Q, 3}, torch::kDouble);
  for (int64_t q = 0; q < Q; ++q) {
    P[0][q][0] = U(rng);
    P[0][q][1] = U(rng);
    P[0][q][2] = Z(rng);
  }
  torch::Tensor Tt = torch::stack({to_tensor(T[0]), to_tensor(T[1]), to_tensor(T[2])}).unsqueeze(0);
  CameraProjection pr = project_to_cameras(P, cams, Tt, {}, 320, 240, ProjectionMode::kDistortionAware);
  int64_t checked = 0;
  for (int n = 0; n < 3; ++n) {
    for (int64_t q = 0; q < Q; ++q) {
      Eigen::Vector3d pe(P[0][q][0].item<double>(), P[0][q][1].item<double>(), P[0][q][2].item<double>());
      Eigen::Vector2d uv;
      const bool ok = cams[size_t(n)].project(T[size_t(n)].inverse() * pe, &uv, true);
      const bool mine = pr.valid[0][n][q].item<bool>();
      // The image border is the only place where the two tests may disagree (>= vs >).
      if (ok != mine) {
        ASSERT_TRUE(ok) << "camera " << n << " point " << q;
        EXPECT_LT(std::min({uv.x() + 0.5, 319.5 - uv.x(), uv.y() + 0.5, 239.5 - uv.y()}), 1e-6);
        continue;
      }
      if (!ok) continue;
      ++checked;
      EXPECT_NEAR(pr.uv[0][n][q][0].item<double>(), uv.x(), 1e-6) << "camera " << n;
      EXPECT_NEAR(pr.uv[0][n][q][1].item<double>(), uv.y(), 1e-6) << "camera " << n;
      EXPECT_NEAR(pr.loc[0][n][q][0].item<float>(), (uv.x() + 0.5) / 320, 1e-5);
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(Projection, ResizedInputAndPinholeAblation) {
  CameraModel cam = testing::make_camera(CameraModel::Type::kRational, 320, 240);
  Transform T = testing::ring_extrinsic(0.3);
  Eigen::Vector3d pe(2.0, 2.2, -0.8);  // ~30 deg off-axis: distortion matters
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.project(T.inverse() * pe, &uv, true));
  torch::Tensor P = torch::tensor({pe.x(), pe.y(), pe.z()}, torch::kDouble).view({1, 1, 3});
  torch::Tensor Tt = to_tensor(T).view({1, 1, 4, 4});
  // Input at a quarter of the resolution: same normalised location, pixel = s (u + 0.5) - 0.5.
  CameraProjection pr = project_to_cameras(P, {cam}, Tt, {}, 80, 60, ProjectionMode::kDistortionAware);
  ASSERT_TRUE(pr.valid[0][0][0].item<bool>());
  EXPECT_NEAR(pr.uv[0][0][0][0].item<double>(), 0.25 * (uv.x() + 0.5) - 0.5, 1e-9);
  EXPECT_NEAR(pr.loc[0][0][0][1].item<float>(), (uv.y() + 0.5) / 240, 1e-6);
  // Pinhole mode ignores distortion: it lands where the undistorted pinhole camera projects.
  CameraProjection pp = project_to_cameras(P, {cam}, Tt, {}, 320, 240, ProjectionMode::kPinhole);
  Eigen::Vector2d uvp;
  ASSERT_TRUE(undistorted_camera(cam).project(T.inverse() * pe, &uvp, true));
  EXPECT_NEAR(pp.uv[0][0][0][0].item<double>(), uvp.x(), 1e-6);
  EXPECT_GT(std::abs(uvp.x() - uv.x()) + std::abs(uvp.y() - uv.y()), 1.0);  // distortion matters here
  // Behind the camera: invalid, finite, loc = -1.
  torch::Tensor Pb = torch::tensor({-3.0, 0.0, 0.0}, torch::kDouble).view({1, 1, 3});
  CameraProjection pb = project_to_cameras(Pb, {cam}, to_tensor(testing::ring_extrinsic(0)).view({1, 1, 4, 4}), {}, 320,
                                           240, ProjectionMode::kDistortionAware);
  EXPECT_FALSE(pb.valid[0][0][0].item<bool>());
  EXPECT_EQ(pb.loc[0][0][0][0].item<float>(), -1.f);
}

TEST(Projection, MaxThetaRejectsFoldBack) {
  // Beyond max_theta_rad a point must be rejected even if its (folded) pixel lies in the image.
  CameraModel cam = testing::make_camera(CameraModel::Type::kKannalaBrandt, 320, 240);
  cam.max_theta_rad = 0.3;
  torch::Tensor P = torch::tensor({1.0, 0.0, 1.0, 0.1, 0.0, 1.0}, torch::kDouble).view({1, 2, 3});  // camera frame
  torch::Tensor I = torch::eye(4, torch::kDouble).view({1, 1, 4, 4});
  CameraProjection pr = project_to_cameras(P, {cam}, I, {}, 320, 240, ProjectionMode::kDistortionAware);
  EXPECT_FALSE(pr.valid[0][0][0].item<bool>());  // theta = 45 deg > 0.3 rad
  EXPECT_TRUE(pr.valid[0][0][1].item<bool>());
}

TEST(WarpBev, KnownEgoMotionsMoveFeaturesWhereExpected) {
  BevGrid g{-4, -4, 0.2, 40, 40};
  torch::Tensor f = torch::zeros({1, 2, 40, 40});
  f[0][0][30][22] = 1.0;  // past cell centre (2.1, 0.5)
  f[0][1][30][22] = 2.0;
  Transform prev = Transform::Identity();
  // Ego moved 1 m forward: the static point is 1 m closer, 5 cells lower in x.
  Transform cur = Transform::Identity();
  cur.translation() = Eigen::Vector3d(1.0, 0, 0);
  torch::Tensor T = to_tensor(prev.inverse() * cur).unsqueeze(0);
  torch::Tensor w = warp_bev(f, T, g);
  EXPECT_NEAR(w[0][0][25][22].item<float>(), 1.0, 1e-5);
  EXPECT_NEAR(w[0][1][25][22].item<float>(), 2.0, 1e-5);
  EXPECT_NEAR(w.sum().item<float>(), 3.0, 1e-5);
  // Ego turned 90 deg left: (2.1, 0.5) in the past frame is (0.5, -2.1) now: cell (22, 9).
  Transform rot = Transform::Identity();
  rot.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  torch::Tensor w2 = warp_bev(f, to_tensor(rot).unsqueeze(0), g);
  EXPECT_NEAR(w2[0][0][22][9].item<float>(), 1.0, 1e-5);
  EXPECT_NEAR(w2.sum().item<float>(), 3.0, 1e-4);
  // Identity reproduces the input.
  torch::Tensor r = torch::randn({2, 3, 40, 40});
  EXPECT_TRUE(torch::allclose(warp_bev(r, torch::eye(4, torch::kDouble).repeat({2, 1, 1}), g), r, 1e-5, 1e-5));
}

TEST(HistoryQueue, WarpsPastFramesAndResetsPerSample) {
  BevGrid g{-4, -4, 0.2, 40, 40};
  HistoryQueue h(2, g);
  auto pose = [](double x) {
    Transform T = Transform::Identity();
    T.translation() = Eigen::Vector3d(x, 0, 0);
    return to_tensor(T).unsqueeze(0);
  };
  torch::Tensor f0 = torch::zeros({1, 1, 40, 40});
  f0[0][0][30][22] = 1.0;
  torch::Tensor o0 = h.fuse(f0, pose(0), {});
  ASSERT_EQ(o0.size(1), 3);
  EXPECT_TRUE(torch::allclose(o0.select(1, 1), f0.select(1, 0)));  // no history: current stands in
  torch::Tensor f1 = torch::zeros({1, 1, 40, 40});
  torch::Tensor o1 = h.fuse(f1, pose(1.0), {});
  EXPECT_NEAR(o1[0][1][25][22].item<float>(), 1.0, 1e-5);  // t-1 warped by the 1 m motion
  torch::Tensor o2 = h.fuse(f1, pose(2.0), {});
  EXPECT_NEAR(o2[0][2][20][22].item<float>(), 1.0, 1e-5);  // t-2 warped by 2 m
  torch::Tensor o3 = h.fuse(f1, pose(2.0), torch::ones({1}, torch::kBool));
  EXPECT_EQ(o3.abs().sum().item<float>(), 0.f);  // sequence start: the history is dropped
  h.set_enabled(false);
  torch::Tensor o4 = h.fuse(f0, pose(5.0), {});
  EXPECT_TRUE(torch::allclose(o4.select(1, 2), f0.select(1, 0)));
  EXPECT_FALSE(o4.requires_grad());
}

TEST(Undistort, RemapTakesEachPinholePixelFromItsDistortedPixel) {
  CameraModel cam = testing::make_camera(CameraModel::Type::kRational, 64, 48);
  cv::Mat raw(48, 64, CV_8UC3);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) raw.at<cv::Vec3b>(v, u) = cv::Vec3b(uchar(u * 3), uchar(v * 5), 7);
  ImageUndistorter und(cam);
  cv::Mat out = und.apply(raw);
  ASSERT_EQ(out.size(), raw.size());
  // Pixel (u, v) of the pinhole image shows the raw pixel where the distorted camera images its ray.
  const int u = 10, v = 8;
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.project(Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1), &uv, true));
  EXPECT_NEAR(out.at<cv::Vec3b>(v, u)[0], 3 * uv.x(), 2.0);
  EXPECT_NEAR(out.at<cv::Vec3b>(v, u)[1], 5 * uv.y(), 3.0);
  EXPECT_THROW(und.apply(cv::Mat(10, 10, CV_8UC3)), InputError);
}

}  // namespace
}  // namespace hocc::models
