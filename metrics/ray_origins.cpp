// Pose maths of the RayIoU ray origins (spec metrics.md section 2.1): pyquaternion's rotation,
// nuScenes pose matrices and SparseOcc's EgoPoseDataset origins. Declared in ray_cast.h.
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "metrics/ray_cast.h"

namespace hocc::metrics {

Eigen::Matrix3d pyquaternion_rotation(const Eigen::Vector4d& q_in) {
  Eigen::Vector4d q = q_in;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(std::abs(1.0 - n2) < 1e-14)) {
    const double n = std::sqrt(n2);
    if (n > 0) q = q / n;
  }
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double Q[4][4] = {{w, -x, -y, -z}, {x, w, -z, y}, {y, z, w, -x}, {z, -y, x, w}};
  const double B[4][4] = {{w, -x, -y, -z}, {x, w, z, -y}, {y, -z, w, x}, {z, y, -x, w}};
  Eigen::Matrix3d R;
  for (int r = 1; r < 4; ++r)
    for (int c = 1; c < 4; ++c) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += Q[r][k] * B[c][k];  // (Q . Bbar^T)[r][c]
      R(r - 1, c - 1) = s;
    }
  return R;
}

Eigen::Matrix4d pose_matrix(const Eigen::Vector3d& t_m, const Eigen::Vector4d& q_wxyz) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = pyquaternion_rotation(q_wxyz);
  m.block<3, 1>(0, 3) = t_m;
  return m;
}

std::vector<Eigen::Vector3d> ego_pose_origins(const std::vector<Eigen::Matrix4d>& G, size_t i, const Eigen::Matrix4d& E,
                                              double limit_m, size_t max_origins) {
  if (i >= G.size()) throw std::invalid_argument("ego_pose_origins: frame index out of range");
  const Eigen::Matrix4d Gi_inv = G[i].partialPivLu().inverse();
  std::vector<Eigen::Vector3d> cands;
  for (size_t j = 0; j < G.size(); ++j) {
    Eigen::Vector3d p(0, 0, 0);
    if (j != i) {
      const Eigen::Matrix4d rel = Gi_inv * G[j];
      for (int a = 0; a < 3; ++a) p[a] = static_cast<double>(static_cast<float>(rel(a, 3)));
    }
    Eigen::Vector3d q;
    for (int r = 0; r < 3; ++r) q[r] = ((E(r, 0) * p[0] + E(r, 1) * p[1]) + E(r, 2) * p[2]) + E(r, 3);
    if (std::abs(q.x()) < limit_m && std::abs(q.y()) < limit_m) cands.push_back(q);
  }
  if (max_origins > 0 && cands.size() > max_origins) {
    // numpy: linspace(0, n-1, m) = arange(m) * ((n-1)/(m-1)), last = n-1 exactly; then round half even
    const double stop = static_cast<double>(cands.size() - 1);
    const double step = stop / static_cast<double>(max_origins - 1);
    std::vector<Eigen::Vector3d> sub;
    for (size_t k = 0; k < max_origins; ++k) {
      const double x = (k + 1 == max_origins) ? stop : static_cast<double>(k) * step;
      sub.push_back(cands[static_cast<size_t>(std::nearbyint(x))]);
    }
    cands = std::move(sub);
  }
  return cands;
}

}  // namespace hocc::metrics
