// Shared fixtures of the models tests: a small camera ring with each camera model type.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/config.h"
#include "core/error.h"
#include "core/transform.h"
#include "models/losses.h"
#include "models/model.h"
#include "common/paths.h"

namespace hocc::models::testing {

/// A 3.2 x 3.2 x 0.8 m grid at 0.1 m (32 x 32 x 8 voxels, ego frame) with 4 classes: the small
/// world of the networks' unit tests.
inline ModelContext tiny_context() {
  ModelContext ctx;
  ctx.grid = GridSpec::from_range(Eigen::Vector3d(-1.6, -1.6, -0.4), Eigen::Vector3d(1.6, 1.6, 0.4), 0.1);
  ctx.num_classes = 4;
  return ctx;
}

/// The humanoid grid with the 14 ids of the home class set (free 0, ignore 255): the shipped configs.
inline ModelContext home_context() {
  ModelContext ctx;
  ctx.grid = GridSpec::humanoid();
  ctx.num_classes = 14;
  return ctx;
}

/// Path of a shipped model config (configs/models/<name>).
inline std::string model_config_path(const std::string& name) {
  return hocc::test::source_dir() + "/configs/models/" + name;
}

/// Expects building the model of `yaml` (a registered model) on `ctx` to fail with an InputError
/// whose message contains `needle` (the config key).
inline void expect_config_error(const std::string& yaml, const std::string& needle, const ModelContext& ctx) {
  try {
    create_model(ConfigNode::parse(yaml, "m.yaml"), ctx);
    ADD_FAILURE() << "no error for " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

/// Camera body (x forward, y left, z up) yawed by `yaw` at height z -> OpenCV optical frame.
inline Transform ring_extrinsic(double yaw, double z = 0.2) {
  Eigen::Matrix3d body_from_optical;
  body_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical z = body x, optical x = -body y, optical y = -body z
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * body_from_optical;
  T.translation() = Eigen::Vector3d(0.05 * std::cos(yaw), 0.05 * std::sin(yaw), z);
  return T;
}

inline CameraModel make_camera(CameraModel::Type type, int w, int h) {
  CameraModel c;
  c.type = type;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.45 * w;
  c.cx = 0.5 * w - 0.5;
  c.cy = 0.5 * h - 0.5;
  c.dist.fill(0);
  if (type == CameraModel::Type::kRational) c.dist = {-0.3, 0.09, 0.001, -0.0005, -0.01, 0.05, 0.0, 0.0};
  if (type == CameraModel::Type::kKannalaBrandt) c.dist = {-0.02, 0.004, -0.001, 0.0002, 0, 0, 0, 0};
  c.max_theta_rad = 1.1;
  return c;
}

/// N cameras around the head, cycling pinhole / rational / Kannala-Brandt.
inline void make_ring(int n, int w, int h, std::vector<CameraModel>* cams, std::vector<Transform>* T) {
  const CameraModel::Type types[3] = {CameraModel::Type::kRational, CameraModel::Type::kKannalaBrandt,
                                      CameraModel::Type::kPinhole};
  for (int i = 0; i < n; ++i) {
    cams->push_back(make_camera(types[i % 3], w, h));
    T->push_back(ring_extrinsic(2 * M_PI * i / n));
  }
}

/// Two frames of one sequence on tiny_context(): floor (class 1) in the two lowest z layers and a
/// box of class 2 + f at a different place in each frame f, seen by a ring of 2 cameras (synthetic
/// images, 10 LiDAR points); the labels at output stride `stride` (downsample_labels). The
/// baselines' overfit tests train on them.
inline void two_box_frames(const OccupancyModel& m, int64_t stride, std::vector<FrameBatch>* frames,
                           std::vector<torch::Tensor>* targets) {
  const ModelContext ctx = tiny_context();
  std::vector<CameraModel> cams;
  std::vector<Transform> T;
  make_ring(2, 320, 240, &cams, &T);
  torch::manual_seed(11);
  for (int f = 0; f < 2; ++f) {
    torch::Tensor lab = torch::zeros({1, 32, 32, 8}, torch::kLong);
    lab.narrow(3, 0, 2).fill_(1);
    lab.narrow(1, 8 + 8 * f, 8).narrow(2, 4, 10).narrow(3, 2, 4).fill_(2 + f);
    FrameBatch b = synthetic_batch(m, ctx, cams, T, 1, 10, 100 + f);
    b.sequence_start = torch::tensor({f == 0});
    frames->push_back(b);
    targets->push_back(downsample_labels(lab, stride, ctx.free_id, ctx.ignore_id));
  }
}

/// Trains `model` on the frames in turn (AdamW, lr 1e-2) for `steps` steps; returns the summed
/// loss of the first two and of the last two steps, and the mIoU over classes 1..K-1 on the
/// frames afterwards (eval mode, history reset). The overfit tests of every network use it.
struct OverfitResult {
  double first_loss = 0, last_loss = 0, miou = 0;
};
inline OverfitResult overfit(OccupancyModel& model, const std::vector<FrameBatch>& frames,
                             const std::vector<torch::Tensor>& targets, int steps, int64_t num_classes) {
  torch::optim::AdamW opt(model.parameters(), torch::optim::AdamWOptions(1e-2).weight_decay(1e-4));
  LossConfig lc;
  OverfitResult r;
  for (int step = 0; step < steps; ++step) {
    const size_t f = size_t(step) % frames.size();
    opt.zero_grad();
    LossTerms t = occupancy_loss(model.forward(frames[f]).logits, targets[f], lc, 0, 255);
    t.total.backward();
    opt.step();
    if (step < 2) r.first_loss += t.total.item<double>();
    if (step >= steps - 2) r.last_loss += t.total.item<double>();
  }
  model.eval();
  model.reset_history();
  torch::NoGradGuard ng;
  std::vector<double> inter(size_t(num_classes), 0), uni(size_t(num_classes), 0);
  for (size_t f = 0; f < frames.size(); ++f) {
    torch::Tensor pred = model.forward(frames[f]).logits.argmax(1);
    for (int64_t k = 1; k < num_classes; ++k) {
      inter[size_t(k)] += ((pred == k) & (targets[f] == k)).sum().item<double>();
      uni[size_t(k)] += ((pred == k) | (targets[f] == k)).sum().item<double>();
    }
  }
  for (int64_t k = 1; k < num_classes; ++k)
    r.miou += inter[size_t(k)] / std::max(1.0, uni[size_t(k)]) / double(num_classes - 1);
  return r;
}

}  // namespace hocc::models::testing
