// The synthetic head rig of the model benchmarks: 6 cameras of 960 x 768 every 60 degrees,
// alternating rational and Kannala-Brandt distortion (like the report's rig), so that
// bench_models and bench_baselines measure on the same inputs.
#pragma once

#include <cmath>
#include <vector>

#include "core/camera.h"
#include "core/transform.h"

namespace hocc::bench {

/// Appends the 6 cameras and their T_ego_from_cam (OpenCV optical frame -> ego, metres).
inline void head_ring(std::vector<CameraModel>* cams, std::vector<Transform>* T) {
  for (int i = 0; i < 6; ++i) {
    CameraModel c;
    c.type = i % 2 ? CameraModel::Type::kKannalaBrandt : CameraModel::Type::kRational;
    c.width = 960;
    c.height = 768;
    c.fx = c.fy = 420;
    c.cx = 479.5;
    c.cy = 383.5;
    c.dist.fill(0);
    if (i % 2) c.dist = {-0.02, 0.004, -0.001, 0.0002, 0, 0, 0, 0};
    else c.dist = {-0.3, 0.09, 0.001, -0.0005, -0.01, 0.05, 0, 0};
    c.max_theta_rad = 1.1;
    cams->push_back(c);
    Eigen::Matrix3d body_from_optical;
    body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    Transform t = Transform::Identity();
    const double yaw = M_PI / 3 * i;
    t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * body_from_optical;
    t.translation() = Eigen::Vector3d(0.06 * std::cos(yaw), 0.06 * std::sin(yaw), 0.1);
    T->push_back(t);
  }
}

}  // namespace hocc::bench
