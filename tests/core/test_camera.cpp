#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "core/camera.h"
#include "core/config.h"
#include "core/rig.h"

using namespace hocc;

namespace {

CameraModel wide_camera(const std::string& model, const std::string& distortion) {
  const std::string y =
      "model: " + model + "\nwidth: 960\nheight: 768\nfov_deg: [118, 92]\ndistortion: " + distortion + "\n";
  return CameraModel::from_config(ConfigNode::parse(y, "test"));
}
CameraModel kb() { return wide_camera("kannala_brandt", "[-0.012, 0.0021, -0.0004, 0.0]"); }
CameraModel rational() { return wide_camera("rational", "[0.10, 0.010, 0.0004, -0.0003, 0.0, 0.50, 0.050, 0.0]"); }

std::vector<Eigen::Vector3d> points_in_view(const CameraModel& c, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, c.width - 1), v(0, c.height - 1), d(0.3, 30);
  std::vector<Eigen::Vector3d> out;
  while (int(out.size()) < n) {
    Eigen::Vector3d r;
    if (c.unproject({u(rng), v(rng)}, &r)) out.push_back(r * d(rng));
  }
  return out;
}

}  // namespace

TEST(Camera, FieldOfViewIsAsConfigured) {
  for (const CameraModel& c : {kb(), rational()}) {
    const Eigen::Vector2d f = c.fov_deg();
    EXPECT_NEAR(f.x(), 118.0, 1e-6);
    EXPECT_NEAR(f.y(), 92.0, 1e-6);
  }
}

TEST(Camera, RationalMatchesCvProjectPoints) {
  const CameraModel c = rational();
  const auto pts = points_in_view(c, 2000, 1);
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K(), c.dist_coeffs(), img);
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(c.project(pts[i], &uv, false));
    EXPECT_NEAR(uv.x(), img[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), img[i].y, 1e-6);
  }
}

TEST(Camera, KannalaBrandtMatchesCvFisheye) {
  const CameraModel c = kb();
  const auto pts = points_in_view(c, 2000, 2);
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  cv::fisheye::projectPoints(obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K(), c.dist_coeffs());
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(c.project(pts[i], &uv, false));
    EXPECT_NEAR(uv.x(), img[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), img[i].y, 1e-6);
  }
}

TEST(Camera, PinholeMatchesCvProjectPoints) {
  const CameraModel c = CameraModel::from_config(
      ConfigNode::parse("model: pinhole\nwidth: 640\nheight: 480\nfx: 400\nfy: 410\ncx: 320.5\ncy: 239\n", "t"));
  const auto pts = points_in_view(c, 500, 3);
  std::vector<cv::Point3d> obj;
  for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), c.K(), c.dist_coeffs(), img);
  for (size_t i = 0; i < pts.size(); ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(c.project(pts[i], &uv));
    EXPECT_NEAR(uv.x(), img[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), img[i].y, 1e-6);
  }
}

// project(unproject(p)) over every pixel of the 118 x 92 deg, 960 x 768 camera.
class RoundTrip : public ::testing::TestWithParam<std::string> {};
TEST_P(RoundTrip, EveryPixel) {
  const CameraModel c = GetParam() == "kannala_brandt" ? kb() : rational();
  double worst = 0;
  int failures = 0;
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      Eigen::Vector3d ray;
      if (!c.unproject({double(u), double(v)}, &ray)) {
        ++failures;
        continue;
      }
      Eigen::Vector2d uv;
      if (!c.project(ray, &uv)) {
        ++failures;
        continue;
      }
      worst = std::max(worst, (uv - Eigen::Vector2d(u, v)).norm());
    }
  EXPECT_EQ(failures, 0);
  EXPECT_LT(worst, 1e-4) << "worst round-trip error in pixels";
}
INSTANTIATE_TEST_SUITE_P(Models, RoundTrip, ::testing::Values("kannala_brandt", "rational"));

TEST(Camera, RejectsBehindAndBeyondTheImage) {
  const CameraModel c = kb();
  Eigen::Vector2d uv;
  EXPECT_FALSE(c.project({0, 0, -1}, &uv));
  EXPECT_FALSE(c.project({1, 0, 0}, &uv));   // 90 deg off axis
  EXPECT_FALSE(c.project({10, 0, 1}, &uv));  // 84 deg: outside the 59 deg half-FOV
  EXPECT_TRUE(c.project({0, 0, 1}, &uv));
  EXPECT_NEAR(uv.x(), c.cx, 1e-12);
  EXPECT_NEAR(uv.y(), c.cy, 1e-12);
}

TEST(Camera, ValidationRejectsFoldingDistortion) {
  // k1 strongly negative: r_d = r (1 + k1 r^2 ...) turns back well inside a wide image.
  const std::string y =
      "model: rational\nwidth: 960\nheight: 768\nfx: 300\nfy: 300\n"
      "distortion: [-0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
  try {
    CameraModel::from_config(ConfigNode::parse(y, "bad.yaml"));
    FAIL() << "folding calibration accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("monotonic"), std::string::npos) << e.what();
  }
  // Denominator root 1 + k4 r^2 = 0 at r = 1 (45 deg): the image border is reached before it,
  // so the calibration is usable, and project() refuses the angles at and beyond the root.
  const std::string y2 =
      "model: rational\nwidth: 960\nheight: 768\nfx: 300\nfy: 300\n"
      "distortion: [0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0]\n";
  const CameraModel c = CameraModel::from_config(ConfigNode::parse(y2, "root.yaml"));
  EXPECT_LT(c.max_theta_rad, M_PI / 4);
  Eigen::Vector2d uv;
  EXPECT_FALSE(c.project({1.0, 0.0, 1.0}, &uv, false));  // exactly at the root
  EXPECT_FALSE(c.project({1.2, 0.0, 1.0}, &uv, false));  // beyond it the model wraps around
}

TEST(Camera, ConfigErrorsNameTheKey) {
  try {
    CameraModel::from_config(ConfigNode::parse("model: fisheye\nwidth: 10\nheight: 10\nfx: 1\nfy: 1\n", "c.yaml"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.yaml: model"), std::string::npos) << e.what();
  }
  try {
    CameraModel::from_config(
        ConfigNode::parse("model: pinhole\nwidth: 10\nheight: 10\nfx: 1\nfy: 1\nfxx: 3\n", "c.yaml"));
  } catch (const InputError& e) {
    FAIL() << "CameraModel alone does not finish() the node: " << e.what();
  }
}

TEST(Camera, RayTableMatchesUnproject) {
  const CameraModel c = kb().scaled(0.125);
  const RayTable t = RayTable::build(c);
  ASSERT_EQ(t.rays.size(), size_t(c.width) * c.height);
  Eigen::Vector3d r;
  ASSERT_TRUE(c.unproject({7, 5}, &r));
  EXPECT_LT((t.rays[5 * c.width + 7].cast<double>() - r).norm(), 1e-6);
}

TEST(Camera, ScaledKeepsFieldOfView) {
  const CameraModel c = kb().scaled(0.25);
  EXPECT_EQ(c.width, 240);
  EXPECT_EQ(c.height, 192);
  EXPECT_NEAR(c.fov_deg().x(), 118.0, 1e-6);
  EXPECT_NEAR(c.fov_deg().y(), 92.0, 1e-6);
}
