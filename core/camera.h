// Camera models: pinhole, pinhole + OpenCV rational distortion, Kannala-Brandt equidistant.
//
// One implementation used by the simulator, the annotation pipeline, the networks and the renderer.
// Camera frame: OpenCV (x right, y down, z forward), metres. Pixel coordinates (u, v): u to the
// right, v down, in pixels, with the centre of the top-left pixel at (0, 0) (OpenCV's convention),
// so the image covers u in [-0.5, width - 0.5], v in [-0.5, height - 0.5].
//
// Models (x = X/Z, y = Y/Z are normalised pinhole coordinates, r^2 = x^2 + y^2):
//   pinhole:  u = fx x + cx, v = fy y + cy
//   rational: (OpenCV's 8 coefficients k1,k2,p1,p2,k3,k4,k5,k6, cv::projectPoints)
//             s = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
//             x'' = x s + 2 p1 x y + p2 (r^2 + 2 x^2), y'' = y s + p1 (r^2 + 2 y^2) + 2 p2 x y
//             u = fx x'' + cx, v = fy y'' + cy
//   kannala_brandt: (cv::fisheye, k1..k4) theta = atan(r),
//             theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//             x'' = (theta_d / r) x, y'' = (theta_d / r) y, u = fx x'' + cx, v = fy y'' + cy
//
// Validity: a strong distortion polynomial folds back beyond some radius, where points from far
// off-axis land inside the image again. validate() scans the whole image: along rays from the
// principal point out to every border pixel it checks that the map is monotonic (positive Jacobian
// determinant) and that the rational denominator has no root, and records max_theta_rad, the
// largest angle off the optical axis that is imaged inside the image border. project() rejects
// points beyond it (and behind the camera), so every accepted pixel has exactly one ray.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace hocc {

class ConfigNode;

struct CameraModel {
  enum class Type { kPinhole, kRational, kKannalaBrandt };

  Type type = Type::kPinhole;
  double fx = 500, fy = 500;  ///< focal lengths, pixels
  double cx = 320, cy = 240;  ///< principal point, pixels
  int width = 640, height = 480;
  /// Distortion coefficients. kRational: OpenCV order k1,k2,p1,p2,k3,k4,k5,k6. kKannalaBrandt:
  /// k1..k4 in [0..3], the rest 0. kPinhole: all 0.
  std::array<double, 8> dist{};
  /// Largest incidence angle (radians from the optical axis) that project() accepts; set by
  /// validate() (until then pi/2).
  double max_theta_rad = 1.5707963267948966;

  /// Projects a camera-frame point to pixels. Returns false (uv untouched when null-safe) for points
  /// behind the camera (Z <= 1e-9 * |p|), beyond max_theta_rad, or outside the image when
  /// `require_inside` is set. Pixels may lie outside the image when require_inside is false.
  bool project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv, bool require_inside = true) const;
  /// Unit ray (camera frame) of a pixel; Newton inverse of the distortion converged to 1e-12 in
  /// normalised coordinates. Returns false where it does not converge (outside the valid region).
  bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* ray_cam) const;
  /// Distorted normalised coordinates (x'', y'') of undistorted ones (x, y), with the 2x2 Jacobian
  /// d(x'', y'')/d(x, y) when `J` is non-null. For kKannalaBrandt at (0,0) the limit is used.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;
  /// Inverse of distort() by Newton's method from (x'', y''); false if it does not converge.
  bool undistort(const Eigen::Vector2d& xy_d, Eigen::Vector2d* xy) const;

  /// Checks the calibration over the whole image and sets max_theta_rad. Throws InputError
  /// naming `where` when the map folds or the denominator vanishes inside the image, or when
  /// intrinsics are not finite / positive.
  void validate(const std::string& where);

  /// Horizontal and vertical field of view, degrees, measured through the model at the image
  /// borders through the principal point.
  Eigen::Vector2d fov_deg() const;
  bool inside(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() <= width - 0.5 && uv.y() <= height - 0.5;
  }

  /// OpenCV matrices for cv::projectPoints / cv::fisheye / cv::initUndistortRectifyMap.
  cv::Mat K() const;
  cv::Mat dist_coeffs() const;  ///< 8 (rational), 4 (kannala_brandt) or 0 values (pinhole)

  /// Same camera with the image scaled by `s` (focal lengths, principal point and size).
  CameraModel scaled(double s) const;
  /// Reads {model: pinhole|rational|kannala_brandt, width, height, fx, fy, cx, cy,
  /// distortion: [...]} or, instead of fx/fy, fov_deg: [h, v] (focal lengths solved so the model
  /// images exactly that field of view). validate() is called.
  static CameraModel from_config(const ConfigNode& node);
  static std::string type_name(Type t);
};

/// Per-pixel unit rays of a camera (the ray table): rays[v * width + u] in the camera frame;
/// `valid[v * width + u]` is 0 where unproject fails. Computed once per camera and reused.
struct RayTable {
  int width = 0, height = 0;
  std::vector<Eigen::Vector3f> rays;
  std::vector<uint8_t> valid;
  static RayTable build(const CameraModel& cam);
};

}  // namespace hocc
