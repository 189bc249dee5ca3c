#include "core/transform.h"

#include <cmath>

#include "core/error.h"

namespace hocc {

Transform make_transform(const Eigen::Vector3d& t, const Eigen::Vector4d& q_wxyz) {
  Eigen::Quaterniond q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
  q.normalize();
  Transform T = Transform::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = t;
  return T;
}

Transform make_transform_rpy(const Eigen::Vector3d& t, double roll, double pitch, double yaw) {
  Transform T = Transform::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

Eigen::Vector4d quaternion_wxyz(const Transform& T) {
  Eigen::Quaterniond q(T.rotation());
  if (q.w() < 0) q.coeffs() *= -1;
  return {q.w(), q.x(), q.y(), q.z()};
}

std::array<double, 16> to_row_major(const Transform& T) {
  std::array<double, 16> m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[r * 4 + c] = T.matrix()(r, c);
  return m;
}

Transform from_row_major(const std::vector<double>& m, const std::string& where) {
  if (m.size() != 16)
    throw InputError(where + ": expected 16 numbers (row-major 4x4), got " + std::to_string(m.size()));
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double v = m[r * 4 + c];
      if (!std::isfinite(v)) throw InputError(where + ": pose holds NaN or Inf");
      M(r, c) = v;
    }
  if (std::abs(M(3, 0)) + std::abs(M(3, 1)) + std::abs(M(3, 2)) > 1e-9 || std::abs(M(3, 3) - 1) > 1e-9)
    throw InputError(where + ": last row of the pose must be [0, 0, 0, 1]");
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0)
    throw InputError(where + ": rotation part of the pose is not orthonormal");
  Transform T = Transform::Identity();
  T.matrix() = M;
  return T;
}

bool is_finite(const Transform& T) { return T.matrix().allFinite(); }

Transform interpolate(const Transform& a, const Transform& b, double s) {
  const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
  Transform T = Transform::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  return T;
}

double yaw_of(const Transform& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return std::atan2(x.y(), x.x());
}

}  // namespace hocc
