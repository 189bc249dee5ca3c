// Motion alignment: on a synthetic room seen from a walk with drifting odometry, the aligned
// poses are much closer to the truth than the odometry; a frame that cannot be registered keeps
// its odometry increment and is listed; the pose error statistics ignore a constant offset.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "data/annotate/align.h"
#include "data/annotate/annotate.h"

namespace hocc::annotate {
namespace {

// Surface points (5 cm spacing) of a closed 8 x 6 x 2.6 m room with a table block and a
// cupboard: structure along every axis, so point-to-plane ICP is constrained in all six.
std::vector<Eigen::Vector3d> room() {
  std::vector<Eigen::Vector3d> pts;
  const double s = 0.05;
  auto box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi) {
    for (double x = lo.x(); x <= hi.x() + 1e-9; x += s)
      for (double y = lo.y(); y <= hi.y() + 1e-9; y += s) {
        pts.emplace_back(x, y, lo.z());
        pts.emplace_back(x, y, hi.z());
      }
    for (double x = lo.x(); x <= hi.x() + 1e-9; x += s)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += s) {
        pts.emplace_back(x, lo.y(), z);
        pts.emplace_back(x, hi.y(), z);
      }
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += s)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += s) {
        pts.emplace_back(lo.x(), y, z);
        pts.emplace_back(hi.x(), y, z);
      }
  };
  box({-4, -3, -1.5}, {4, 3, 1.1});            // the room (ego z = 0 at head height)
  box({0.5, 1.0, -1.5}, {1.7, 1.8, -0.75});    // a table block
  box({-3.9, -2.9, -1.5}, {-3.3, -1.2, 0.6});  // a cupboard
  return pts;
}

struct Walk {
  std::vector<Transform> truth, odometry;
  std::vector<std::vector<Eigen::Vector3d>> sweeps;  // ego frame
};

Walk walk(size_t frames) {
  const std::vector<Eigen::Vector3d> world = room();
  Walk w;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  Transform odo = Transform::Identity();
  for (size_t f = 0; f < frames; ++f) {
    const double t = double(f) / double(frames - 1);
    const Transform T = make_transform_rpy({-2.5 + 4.5 * t, -1.0 + 1.2 * t, 0.0}, 0.0, 0.0, 0.6 * t);
    if (f > 0) {  // odometry: the true increment with a bias and noise (about 3 cm and 0.6 deg per frame)
      const Transform inc = w.truth.back().inverse() * T;
      const Transform err = make_transform_rpy({0.02 + 0.005 * noise(rng), 0.015 + 0.005 * noise(rng), 0.002}, 0, 0,
                                               0.01 + 0.002 * noise(rng));
      odo = odo * inc * err;
    } else {
      odo = T;
    }
    w.truth.push_back(T);
    w.odometry.push_back(odo);
    std::vector<Eigen::Vector3d> sweep;
    const Transform ego_from_world = T.inverse();
    for (size_t i = f % 3; i < world.size(); i += 3) {  // a different third of the surface each frame
      const Eigen::Vector3d p = ego_from_world * world[i];
      if (p.norm() < 6.0) sweep.push_back(p + 0.005 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    w.sweeps.push_back(std::move(sweep));
  }
  return w;
}

TEST(Align, IcpBringsDriftingOdometryBackToTheTruth) {
  const Walk w = walk(20);
  AlignReport rep;
  const std::vector<Transform> aligned = align_poses(w.sweeps, w.odometry, AlignOptions{}, &rep);
  const PoseErrorStats odo = pose_error(w.odometry, w.truth), al = pose_error(aligned, w.truth);
  EXPECT_GT(odo.trans_max_m, 0.3);  // the test walk drifts
  EXPECT_GT(odo.yaw_max_deg, 5.0);
  EXPECT_LT(al.trans_max_m, 0.03) << "odometry max " << odo.trans_max_m;
  EXPECT_LT(al.yaw_max_deg, 0.5) << "odometry max " << odo.yaw_max_deg;
  EXPECT_TRUE(rep.failed.empty()) << rep.reasons.front();
  ASSERT_EQ(rep.fitness.size(), 20u);
  for (double f : rep.fitness) EXPECT_GT(f, 0.9);
  // Deterministic: the same input gives the same poses, bit for bit.
  const std::vector<Transform> again = align_poses(w.sweeps, w.odometry, AlignOptions{});
  for (size_t f = 0; f < aligned.size(); ++f) EXPECT_TRUE(aligned[f].matrix() == again[f].matrix()) << f;
}

TEST(Align, AFrameThatCannotBeRegisteredKeepsItsOdometryIncrement) {
  Walk w = walk(6);
  w.sweeps[3].clear();  // no static points
  AlignReport rep;
  const std::vector<Transform> aligned = align_poses(w.sweeps, w.odometry, AlignOptions{}, &rep);
  ASSERT_EQ(rep.failed, std::vector<size_t>{3});
  EXPECT_EQ(rep.reasons[0], "no static points");
  const Transform expect = aligned[2] * (w.odometry[2].inverse() * w.odometry[3]);
  EXPECT_TRUE(aligned[3].isApprox(expect, 1e-12));
  // A correction above the jump threshold fails too: allow none.
  AlignOptions strict;
  strict.max_jump_m = 1e-6;
  AlignReport rep2;
  align_poses(walk(4).sweeps, walk(4).odometry, strict, &rep2);
  EXPECT_EQ(rep2.failed.size(), 3u);
  EXPECT_THROW(align_poses(w.sweeps, {w.odometry[0]}, AlignOptions{}), InputError);
  EXPECT_THROW(parse_alignment("gicp"), InputError);
}

TEST(Align, ScalesAreCheckedCoarseToFine) {
  AnnotateOptions opt;
  EXPECT_NO_THROW(check_annotate_options(opt));  // the default 0.4, 0.2, 0.1
  for (const std::vector<double>& bad :
       {std::vector<double>{}, {0.1, 0.2}, {0.2, 0.2}, {0.4, 0.0}, {3.0, 0.1}, {0.4, 0.005}}) {
    opt.align_options.voxel_sizes_m = bad;
    EXPECT_THROW(check_annotate_options(opt), InputError) << bad.size();
  }
  opt.align_options.voxel_sizes_m = {0.4, 0.2, 0.1, 0.05};
  EXPECT_NO_THROW(check_annotate_options(opt));
}

TEST(Align, PoseErrorIgnoresAConstantOffset) {
  std::vector<Transform> truth, shifted, off;
  const Transform offset = make_transform_rpy({5, -3, 1}, 0, 0, 1.0);
  for (int f = 0; f < 5; ++f) {
    truth.push_back(make_transform_rpy({0.5 * f, 0.1 * f, 0}, 0, 0, 0.1 * f));
    shifted.push_back(offset * truth.back());
    off.push_back(truth.back() * make_transform_rpy({0.1 * f, 0, 0}, 0, 0, 0.01 * f));
  }
  const PoseErrorStats z = pose_error(shifted, truth);
  EXPECT_LT(z.trans_max_m, 1e-9);
  EXPECT_LT(z.yaw_max_deg, 1e-9);
  const PoseErrorStats e = pose_error(off, truth);
  EXPECT_NEAR(e.trans_max_m, 0.4, 1e-9);
  EXPECT_NEAR(e.trans_median_m, 0.2, 1e-9);
  EXPECT_NEAR(e.yaw_max_deg, 0.04 * 57.29577951308232, 1e-9);
}

}  // namespace
}  // namespace hocc::annotate
