// Majority vote, tie rule, cell accumulation, DDA traversal and the visibility masks on
// hand-made grids.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/classset.h"
#include "data/annotate/visibility.h"
#include "data/annotate/voxelize.h"
#include "scene_util.h"

using namespace hocc;
using namespace hocc::annotate;

namespace {

ClassSet home() { return ClassSet::load(test::home_classes()); }

}  // namespace

TEST(Voxelize, MajorityLabelAndTieRule) {
  const ClassSet cs = home();
  const int S = cs.num_ids() + 1;
  std::vector<uint32_t> c(S, 0);
  EXPECT_EQ(majority_label(cs, c.data()), cs.free_id);  // no points: free
  c[6] = 2;                                             // wall x2
  c[3] = 3;                                             // chair x3
  EXPECT_EQ(majority_label(cs, c.data()), 3);           // plain majority
  c[4] = 3;                                             // table x3 ties chair x3
  EXPECT_EQ(majority_label(cs, c.data()), 3);           // lower id wins
  c[1] = 3;
  EXPECT_EQ(majority_label(cs, c.data()), 1);
  std::fill(c.begin(), c.end(), 0);
  c[S - 1] = 9;  // only unlabelled points
  EXPECT_EQ(majority_label(cs, c.data()), cs.ignore_id);
  c[12] = 1;  // one labelled point beats 9 unlabelled
  EXPECT_EQ(majority_label(cs, c.data()), 12);
}

TEST(Voxelize, LabelSlots) {
  const ClassSet cs = home();
  EXPECT_EQ(label_slot(cs, 6), 6);
  EXPECT_EQ(label_slot(cs, cs.free_id), cs.num_ids());  // a free-labelled point: unknown class
  EXPECT_EQ(label_slot(cs, cs.ignore_id), cs.num_ids());
  EXPECT_EQ(label_slot(cs, 200), cs.num_ids());
}

TEST(Voxelize, PointsVoteInTheirVoxel) {
  const ClassSet cs = home();
  const GridSpec g = test::small_grid();
  // Voxel A (centre 0.05, 0.05, 0.05): 2 floor, 2 wall -> floor? no: tie 5 vs 6 -> 5 (lower id).
  // Voxel B (1.05, ...): 1 chair, 2 objects -> objects (12). Voxel C: one ignore point -> 255.
  // Voxel D: one free-labelled point -> 255. Points outside the grid change nothing.
  std::vector<Eigen::Vector3f> p = {{0.01f, 0.02f, 0.03f}, {0.09f, 0.01f, 0.05f}, {0.05f, 0.05f, 0.05f},
                                    {0.02f, 0.08f, 0.01f}, {1.01f, 0.05f, 0.05f}, {1.05f, 0.05f, 0.05f},
                                    {1.09f, 0.01f, 0.09f}, {2.05f, 0.05f, 0.05f}, {3.05f, 0.05f, 0.05f},
                                    {9.0f, 0.0f, 0.0f},    {0.0f, 0.0f, -3.0f}};
  std::vector<uint8_t> l = {5, 6, 6, 5, 3, 12, 12, 255, 0, 6, 6};
  const auto sem = voxelize_points(g, cs, p, l);
  auto at = [&](double x, double y, double z) {
    const auto v = *g.voxel_of({x, y, z});
    return int(sem[g.flat(v.x(), v.y(), v.z())]);
  };
  EXPECT_EQ(at(0.05, 0.05, 0.05), 5);
  EXPECT_EQ(at(1.05, 0.05, 0.05), 12);
  EXPECT_EQ(at(2.05, 0.05, 0.05), 255);
  EXPECT_EQ(at(3.05, 0.05, 0.05), 255);
  size_t occupied = 0;
  for (uint8_t s : sem) occupied += s != cs.free_id;
  EXPECT_EQ(occupied, 4u);
}

TEST(Voxelize, CellCloudKeepsCountsAndCentroids) {
  CellCloud cc(0.05, 4);
  EXPECT_TRUE(cc.add({0.01, 0.01, 0.01}, 1));
  EXPECT_TRUE(cc.add({0.03, 0.02, 0.04}, 1));
  EXPECT_TRUE(cc.add({0.04, 0.04, 0.04}, 2));
  EXPECT_TRUE(cc.add({-0.01, 0.01, 0.01}, 3));  // another cell (negative side)
  EXPECT_FALSE(cc.add({1e6, 0, 0}, 1));         // beyond the cell range
  EXPECT_FALSE(cc.add({std::nan(""), 0, 0}, 1));
  ASSERT_EQ(cc.size(), 2u);
  EXPECT_EQ(cc.num_points(), 4u);
  EXPECT_EQ(cc.counts(0)[1], 2u);
  EXPECT_EQ(cc.counts(0)[2], 1u);
  EXPECT_EQ(cc.counts(1)[3], 1u);
  EXPECT_NEAR(cc.centroid(0).x(), (0.01 + 0.03 + 0.04) / 3, 1e-6);
  // Many points: the hash grows and keeps every cell distinct.
  CellCloud big(0.05, 2);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) big.add({i * 0.05 + 0.01, j * 0.05 + 0.01, 0.01}, (i + j) % 2);
  EXPECT_EQ(big.size(), 10000u);
  CellCloud merged(0.05, 2);
  merged.merge(big);
  merged.merge(big);
  EXPECT_EQ(merged.size(), 10000u);
  EXPECT_EQ(merged.num_points(), 20000u);
  for (size_t i = 0; i < merged.size(); ++i) EXPECT_EQ(merged.counts(i)[0] + merged.counts(i)[1], 2u);
}

TEST(Visibility, TraversalMatchesDenseSampling) {
  const GridSpec g = test::small_grid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-5, 5);
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d o(U(rng), U(rng), U(rng) * 0.3), e(U(rng), U(rng), U(rng) * 0.3);
    std::vector<size_t> walked;
    traverse(g, o, e - o, 1.0, [&](size_t v) {
      walked.push_back(v);
      return true;
    });
    // Consecutive voxels are face neighbours, each voxel once.
    EXPECT_EQ(std::set<size_t>(walked.begin(), walked.end()).size(), walked.size());
    // Dense samples away from voxel corners land in walked voxels, and every walked voxel is met.
    std::set<size_t> sampled;
    const int steps = 20000;
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector3d p = o + (e - o) * (double(s) / steps);
      auto v = g.voxel_of(p);
      if (v) sampled.insert(g.flat(v->x(), v->y(), v->z()));
    }
    const std::set<size_t> ws(walked.begin(), walked.end());
    size_t missing = 0;
    for (size_t v : sampled) missing += !ws.count(v);
    EXPECT_EQ(missing, 0u) << "ray " << n;
    // A walked voxel that no sample met is only grazed: the segment passes within a step of it.
    const double step = (e - o).norm() / steps;
    for (size_t v : ws) {
      if (sampled.count(v)) continue;
      const int i = int(v / (g.dims.y() * g.dims.z())), j = int(v / g.dims.z() % g.dims.y()), k = int(v % g.dims.z());
      const Eigen::Vector3d lo = g.min_m + Eigen::Vector3d(i, j, k) * g.voxel_m,
                            hi = lo + Eigen::Vector3d::Constant(g.voxel_m);
      double dmin = INFINITY;
      for (int s = 0; s <= steps; ++s) {
        const Eigen::Vector3d p = o + (e - o) * (double(s) / steps);
        dmin = std::min(dmin, (p - p.cwiseMax(lo).cwiseMin(hi)).norm());
      }
      EXPECT_LE(dmin, step) << "ray " << n << " voxel " << v;
    }
  }
}

TEST(Visibility, LidarMaskStopsAtTheReturn) {
  const GridSpec g = test::small_grid();
  std::vector<uint8_t> mask(g.num_voxels(), 0);
  // A return at x = 2.05 straight ahead of a sensor at the origin: voxels x in [0, 2.1) marked.
  mark_lidar_rays(g, {Eigen::Vector3f(0.01f, 0.05f, 0.05f)}, {Eigen::Vector3f(2.05f, 0.05f, 0.05f)}, &mask);
  const auto j = g.voxel_of({0, 0.05, 0.05})->y(), k = g.voxel_of({0, 0.05, 0.05})->z();
  const int i0 = g.voxel_of({0.01, 0, 0})->x(), i1 = g.voxel_of({2.05, 0, 0})->x();
  size_t n = 0;
  for (uint8_t m : mask) n += m;
  EXPECT_EQ(n, size_t(i1 - i0 + 1));
  for (int i = i0; i <= i1; ++i) EXPECT_EQ(mask[g.flat(i, j, k)], 1) << i;
  EXPECT_EQ(mask[g.flat(i1 + 1, j, k)], 0);
}

TEST(Visibility, CameraMaskWithAKnownOccluder) {
  const ClassSet cs = home();
  const GridSpec g = test::small_grid();
  // A wall (class 6) filling the plane x in [2.0, 2.1), |y| < 1, z in [-1, 0.5): a camera at the
  // origin looking along +x sees the wall and the free space before it, never what is behind.
  std::vector<uint8_t> sem(g.num_voxels(), cs.free_id);
  for (int j = 0; j < g.dims.y(); ++j)
    for (int k = 0; k < g.dims.z(); ++k) {
      const Eigen::Vector3d c = g.center(60, j, k);
      if (std::abs(c.y()) < 1 && c.z() > -1 && c.z() < 0.5) sem[g.flat(60, j, k)] = 6;
    }
  // A box behind the wall: occupied but hidden.
  const auto hidden = *g.voxel_of({3.05, 0.05, 0.05});
  sem[g.flat(hidden.x(), hidden.y(), hidden.z())] = 3;
  const Rig rig = test::test_rig();
  const RayTable rays = reduced_ray_table(rig.cameras[0].model, 1);
  std::vector<uint8_t> mask(g.num_voxels(), 0);
  const Transform T = Transform(Eigen::Translation3d(0.0, 0.0, 0.0)) * body_from_optical();
  EXPECT_EQ(mark_camera_visible(g, sem, cs.free_id, T, rays, &mask), size_t(64 * 48));
  EXPECT_EQ(mask[g.flat(hidden.x(), hidden.y(), hidden.z())], 0);
  for (int i = 61; i < g.dims.x(); ++i)  // nothing behind the wall within its shadow
    for (int j = 0; j < g.dims.y(); ++j)
      for (int k = 0; k < g.dims.z(); ++k) {
        const Eigen::Vector3d c = g.center(i, j, k);
        // Shadow of the wall seen from the origin: |y| / x < 1 / 2.1 and z / x in (-1/2.1, 0.5/2.1).
        if (std::abs(c.y()) / c.x() < 0.9 / 2.1 && c.z() / c.x() > -0.9 / 2.1 && c.z() / c.x() < 0.4 / 2.1) {
          ASSERT_EQ(mask[g.flat(i, j, k)], 0) << i << " " << j << " " << k;
        }
      }
  // The wall's centre part and the free voxels before it are seen.
  for (double y : {-0.45, 0.05, 0.45}) {
    const auto w = *g.voxel_of({2.05, y, 0.05});
    EXPECT_EQ(mask[g.flat(w.x(), w.y(), w.z())], 1);
    const auto f = *g.voxel_of({1.05, y * 0.5, 0.05});
    EXPECT_EQ(mask[g.flat(f.x(), f.y(), f.z())], 1);
  }
  // Behind the camera (outside its field of view): not seen.
  const auto back = *g.voxel_of({-1.05, 0.05, 0.05});
  EXPECT_EQ(mask[g.flat(back.x(), back.y(), back.z())], 0);
  // Without the wall the hidden box is seen.
  std::vector<uint8_t> sem2(g.num_voxels(), cs.free_id);
  sem2[g.flat(hidden.x(), hidden.y(), hidden.z())] = 3;
  std::vector<uint8_t> mask2(g.num_voxels(), 0);
  mark_camera_visible(g, sem2, cs.free_id, T, rays, &mask2);
  EXPECT_EQ(mask2[g.flat(hidden.x(), hidden.y(), hidden.z())], 1);
}
