// Hand-computed tiny cases for each edge case, merge == single run, presets and configs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "common/scored_results.h"
#include "common/test_util.h"
#include "core/error.h"
#include "metrics/confusion.h"
#include "metrics/evaluator.h"
#include "metrics/ray_cast.h"
#include "metrics/ray_iou.h"

using namespace hocc;
using namespace hocc::metrics;

namespace {
// 4 x 1 x 1 grid along x, 1 m voxels, x in [0, 4)
GridSpec line_grid() { return GridSpec::from_range({0, 0, 0}, {4, 1, 1}, 1.0); }
RayPattern plus_x() { return RayPattern::from_angles("x", {0.0}, {0.0}); }
}  // namespace

TEST(ConfusionEdge, ClassAbsentAndPred255) {
  // 3 ids, free = 2. GT: 0 0 2 2 255; pred: 0 1 2 255 0
  const uint8_t g[] = {0, 0, 2, 2, 255}, p[] = {0, 1, 2, 255, 0};
  ConfusionAccumulator a(3, 2);
  a.update(g, p, nullptr, nullptr, 5, MaskPolicy::kNone);
  EXPECT_EQ(a.count(0, 0), 1u);
  EXPECT_EQ(a.count(0, 1), 1u);
  EXPECT_EQ(a.count(2, 2), 1u);
  EXPECT_EQ(a.count(2, 3), 1u);  // pred 255 -> invalid column
  EXPECT_EQ(a.total(), 4u);      // GT 255 dropped
  const auto cv = a.compute({0, 1}, NanRule::kCvpr2023);
  EXPECT_DOUBLE_EQ(cv.iou[0], 0.5);  // 1 / (2 + 1 - 1)
  EXPECT_DOUBLE_EQ(cv.iou[1], 0.0);  // predicted, absent from GT -> 0 under CVPR2023
  EXPECT_DOUBLE_EQ(cv.miou, 0.25);
  const auto so = a.compute({0, 1}, NanRule::kSparseOcc);
  EXPECT_TRUE(std::isnan(so.iou[1]));  // absent from GT -> NaN under SparseOcc
  EXPECT_DOUBLE_EQ(so.miou, 0.5);
  EXPECT_DOUBLE_EQ(cv.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(cv.recall[0], 0.5);
  // geometric: GT occupied {0,0}, free {2,2}; pred occupied = {0,1,255}
  const auto gh = a.geometric_hist();
  EXPECT_EQ(gh[0], 2u);  // occ-occ
  EXPECT_EQ(gh[2], 1u);  // free-occ (pred 255)
  EXPECT_EQ(gh[3], 1u);
  EXPECT_DOUBLE_EQ(cv.geometric_iou, 2.0 / 3.0);
  // a class absent from both -> NaN under both rules
  ConfusionAccumulator b(4, 3);
  b.update(g, p, nullptr, nullptr, 2, MaskPolicy::kNone);
  EXPECT_TRUE(std::isnan(b.compute({0, 1, 2}, NanRule::kCvpr2023).iou[2]));
}

TEST(ConfusionEdge, MaskPoliciesAndSimdTail) {
  // 37 voxels (SIMD blocks + scalar tail), all GT 0, pred alternating 0/1
  std::vector<uint8_t> g(37, 0), p(37), mc(37), ml(37);
  for (int i = 0; i < 37; ++i) {
    p[i] = i % 2;
    mc[i] = i % 3 == 0;
    ml[i] = i % 5 == 0;
  }
  auto count_sel = [&](auto f) {
    uint64_t n = 0;
    for (int i = 0; i < 37; ++i) n += f(i);
    return n;
  };
  const std::vector<std::pair<MaskPolicy, uint64_t>> cases = {
      {MaskPolicy::kNone, 37},
      {MaskPolicy::kCamera, count_sel([&](int i) { return mc[i] != 0; })},
      {MaskPolicy::kLidar, count_sel([&](int i) { return ml[i] != 0; })},
      {MaskPolicy::kCameraAndLidar, count_sel([&](int i) { return mc[i] && ml[i]; })}};
  for (const auto& [pol, n] : cases) {
    ConfusionAccumulator a(3, 2);
    a.update(g.data(), p.data(), mc.data(), ml.data(), 37, pol);
    EXPECT_EQ(a.total(), n) << to_string(pol);
  }
  ConfusionAccumulator a(3, 2);
  EXPECT_THROW(a.update(g.data(), p.data(), nullptr, nullptr, 37, MaskPolicy::kCamera), std::invalid_argument);
}

TEST(ConfusionEdge, MergeEqualsSingleRunAndJson) {
  std::vector<uint8_t> g(1000), p(1000);
  for (int i = 0; i < 1000; ++i) {
    g[i] = (i * 7) % 5;
    p[i] = (i * 3) % 5;
  }
  ConfusionAccumulator all(5, 0), a(5, 0), b(5, 0);
  all.update(g.data(), p.data(), nullptr, nullptr, 1000, MaskPolicy::kNone);
  a.update(g.data(), p.data(), nullptr, nullptr, 400, MaskPolicy::kNone);
  b.update(g.data() + 400, p.data() + 400, nullptr, nullptr, 600, MaskPolicy::kNone);
  b.merge(ConfusionAccumulator::from_json(a.to_json(), "test"));
  EXPECT_TRUE(b == all);
  EXPECT_THROW(ConfusionAccumulator::from_json(nlohmann::json::parse(R"({"num_ids":2,"free_id":0,"hist":[[1]]})"), "x"),
               InputError);
}

TEST(RayCastEdge, OriginInsideOccupiedVoxel) {
  // origin at x = 0.5 inside occupied voxel 0: depth = its exit distance (0.5 m), label of voxel 0
  const GridSpec g = line_grid();
  const uint8_t sem[] = {1, 0, 0, 0};  // free = 0
  for (bool fast : {false, true}) {
    const auto h = fast ? cast_rays(g, sem, 0, {{0.5, 0.5, 0.5}}, plus_x())
                        : cast_rays_reference(g, sem, 0, {{0.5, 0.5, 0.5}}, plus_x());
    ASSERT_EQ(h.size(), 1u);
    EXPECT_EQ(h[0].label, 1);
    EXPECT_FLOAT_EQ(h[0].depth_m, 0.5f);
    EXPECT_EQ(h[0].voxel, 0u);
  }
}

TEST(RayCastEdge, HitExitDistanceAndMiss) {
  const GridSpec g = line_grid();
  const uint8_t sem[] = {0, 0, 3, 0};
  const auto h = cast_rays(g, sem, 0, {{0.5, 0.5, 0.5}}, plus_x());
  EXPECT_EQ(h[0].label, 3);
  EXPECT_FLOAT_EQ(h[0].depth_m, 2.5f);  // leaves voxel 2 at x = 3
  const uint8_t empty[] = {0, 0, 0, 0};
  const auto m = cast_rays(g, empty, 0, {{0.5, 0.5, 0.5}}, plus_x());
  EXPECT_EQ(m[0].label, 0);             // last voxel, free
  EXPECT_FLOAT_EQ(m[0].depth_m, 3.5f);  // exit of the grid
  EXPECT_EQ(m[0].voxel, 3u);
}

TEST(RayCastEdge, RayNeverEntersGrid) {
  // origin above the grid pointing further up: never inside -> depth -1 voxel, label sem[0,0,0]
  const GridSpec g = line_grid();
  const uint8_t sem[] = {5, 0, 0, 0};
  const RayPattern up = RayPattern::from_angles("up", {1.2}, {0.0});
  for (bool fast : {false, true}) {
    const auto h =
        fast ? cast_rays(g, sem, 0, {{0.5, 0.5, 3.0}}, up) : cast_rays_reference(g, sem, 0, {{0.5, 0.5, 3.0}}, up);
    EXPECT_EQ(h[0].entered, 0);
    EXPECT_FLOAT_EQ(h[0].depth_m, -1.0f);
    EXPECT_EQ(h[0].label, 5);
  }
  // its row is dropped by the tally only if the label is free; with sem[0] = free it is dropped
  const uint8_t sem_free[] = {0, 0, 0, 0};
  const auto h = cast_rays(g, sem_free, 0, {{0.5, 0.5, 3.0}}, up);
  RayTally t(6, 0, {1});
  t.update(h.data(), h.data(), 1);
  EXPECT_EQ(t.rows(), 0u);
}

TEST(RayCastEdge, PairEqualsSingleAndReference) {
  // random grid, both paths and the two-grid traversal agree row for row
  const GridSpec g = GridSpec::from_range({-4, -4, -1}, {4, 4, 1}, 0.25);
  std::vector<uint8_t> a(g.num_voxels()), b(g.num_voxels());
  uint32_t s = 1;
  for (size_t i = 0; i < a.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    a[i] = (s >> 24) < 8 ? (s >> 8) % 4 + 1 : 0;
    b[i] = (s >> 16) % 64 < 4 ? 255 : ((s >> 24) < 6 ? 2 : 0);  // pred 255 is occupied
  }
  const std::vector<Eigen::Vector3d> o = {{0.1, 0.2, 0.3}, {-3.9, 3.9, -0.9}, {5, 5, 0}};
  const RayPattern pat = RayPattern::sparseocc();
  const auto ra = cast_rays_reference(g, a.data(), 0, o, pat), rb = cast_rays_reference(g, b.data(), 0, o, pat);
  std::vector<RayHit> pa, pb;
  RayCastOptions opt;
  opt.threads = 2;
  cast_rays_pair(g, a.data(), b.data(), 0, o, pat, opt, pa, pb);
  ASSERT_EQ(pa.size(), ra.size());
  size_t labels255 = 0;
  for (size_t k = 0; k < ra.size(); ++k) {
    ASSERT_EQ(pa[k].label, ra[k].label) << k;
    ASSERT_EQ(pa[k].depth_m, ra[k].depth_m) << k;
    ASSERT_EQ(pb[k].label, rb[k].label) << k;
    ASSERT_EQ(pb[k].depth_m, rb[k].depth_m) << k;
    labels255 += pb[k].label == 255;
  }
  EXPECT_GT(labels255, 0u);
}

TEST(RayTallyEdge, StrictThresholdAndPred255) {
  RayHit g1{0, 1.0f, 1, 1}, p1{0, 2.0f, 1, 1};    // |d| = 1: not < 1, TP at 2
  RayHit g2{0, 1.0f, 1, 1}, p2{0, 1.0f, 255, 1};  // pred 255: FN for class 1, no FP
  RayHit g3{0, 1.0f, 0, 1}, p3{0, 1.0f, 2, 1};    // GT free: dropped
  const RayHit gt[] = {g1, g2, g3}, pr[] = {p1, p2, p3};
  RayTally t(3, 0, {1, 2});
  t.update(gt, pr, 3);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.gt_cnt(1), 2u);
  EXPECT_EQ(t.pred_cnt(1), 1u);
  EXPECT_EQ(t.pred_cnt(2), 0u);
  EXPECT_EQ(t.tp(0, 1), 0u);
  EXPECT_EQ(t.tp(1, 1), 1u);
  const auto r = t.compute({1, 2});
  EXPECT_DOUBLE_EQ(r.iou[1][1], 0.5);    // 1 / (2 + 1 - 1)
  EXPECT_TRUE(std::isnan(r.iou[0][2]));  // absent from GT and pred
  EXPECT_DOUBLE_EQ(r.ray_iou, 0.25);     // nanmean(0, 0.5)
  EXPECT_TRUE(RayTally::from_json(t.to_json(), "t") == t);
}

TEST(FixedSumEdge, ExactAndOrderIndependent) {
  FixedSum a, b;
  const double xs[] = {0.1, 0.7, 1e-9, 123.456, 0.3333333333333333};
  for (double x : xs) a.add(x);
  for (int i = 4; i >= 0; --i) b.add(xs[i]);
  EXPECT_TRUE(a == b);
  EXPECT_NEAR(a.value(), 0.1 + 0.7 + 1e-9 + 123.456 + 0.3333333333333333, 1e-12);
  EXPECT_TRUE(FixedSum::from_string(a.to_string(), "x") == a);
  EXPECT_EQ(round_to_half(1.0f), 1.0f);
  EXPECT_EQ(round_to_half(0.1f), 0.0999755859375f);
  EXPECT_EQ(round_to_half(2049.0f), 2048.0f);  // tie to even
}

TEST(Presets, LoadAndRoundTrip) {
  for (const char* name : {"occ3d", "humanoid", "humanoid-rig-lidar"}) {
    const MetricConfig c = MetricConfig::preset_named(name);
    EXPECT_EQ(c.preset, name);
    const MetricConfig d = MetricConfig::from_json(c.to_json(), "t");
    EXPECT_EQ(d.to_json(), c.to_json()) << name;
  }
  const MetricConfig o = MetricConfig::preset_named("occ3d");
  EXPECT_EQ(o.grid, GridSpec::occ3d());
  EXPECT_EQ(o.free_id, 17);
  EXPECT_EQ(o.evaluated.size(), 17u);
  EXPECT_EQ(o.pattern.dirs.size(), 14040u);
  EXPECT_EQ(o.mask, MaskPolicy::kCamera);
  const MetricConfig h = MetricConfig::preset_named("humanoid");
  EXPECT_EQ(h.grid.dims, Eigen::Vector3i(200, 200, 24));
  EXPECT_EQ(h.free_id, 0);
  EXPECT_EQ(h.evaluated.front(), 1);
  EXPECT_EQ(h.evaluated.back(), 12);
  ASSERT_EQ(h.ray_variants.size(), 2u);
  EXPECT_EQ(h.ray_variants[1].name, "RayIoU-fine");
  EXPECT_EQ(h.bands.size(), 3u);
  EXPECT_THROW(MetricConfig::preset_named("nope"), InputError);
}

TEST(Presets, BadConfigKeysAreErrors) {
  const auto p = std::filesystem::temp_directory_path() / ("hocc_metric_cfg_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << "grid: {range_m: [-8, -8, -1.6, 8, 8, 1.6], voxel_m: 0.4}\nclasses: occ3d\nmaks: camera\n";
  EXPECT_THROW(MetricConfig::load(p), InputError);
  std::ofstream(p) << "grid: {range_m: [-8, -8, -1.6, 8, 8, 1.6], voxel_m: 0.4}\nclasses: occ3d\nmask: camera\n"
                      "rays: {variants: [{name: RayIoU, thresholds_m: [1, 2, 4]}], fixed_origins: [[0, 0, 0]]}\n";
  const MetricConfig c = MetricConfig::load(p);
  EXPECT_EQ(c.grid.dims, Eigen::Vector3i(40, 40, 8));
  // A class evaluated twice (it would weigh double in mIoU) and two classes of one name.
  std::ofstream(p) << "grid: {range_m: [-8, -8, -1.6, 8, 8, 1.6], voxel_m: 0.4}\n"
                      "classes: {names: [free, a, b], free_id: 0, evaluated: [1, 2, 1]}\n";
  EXPECT_NE(test::error_of([&] { MetricConfig::load(p); }).find("evaluated id 1 is listed twice"), std::string::npos);
  std::ofstream(p) << "grid: {range_m: [-8, -8, -1.6, 8, 8, 1.6], voxel_m: 0.4}\n"
                      "classes: {names: [free, a, a], free_id: 0}\n";
  EXPECT_NE(test::error_of([&] { MetricConfig::load(p); }).find("class name 'a' is used twice"), std::string::npos);
  EXPECT_EQ(c.fixed_origins.size(), 1u);
  std::filesystem::remove(p);
}

TEST(EvaluatorEdge, ShardsMergeToSingleRunAndBootstrapIsSeeded) {
  MetricConfig c;
  c.preset = "tiny";
  c.grid = GridSpec::from_range({-2, -2, 0}, {2, 2, 1}, 0.5);
  c.class_names = {"free", "a", "b"};
  c.free_id = 0;
  c.evaluated = {1, 2};
  c.mask = MaskPolicy::kNone;
  c.bands = {{0, 1}, {1, 3}};
  c.bootstrap_resamples = 50;
  const size_t n = c.grid.num_voxels();
  std::vector<std::vector<uint8_t>> gts, preds;
  for (int f = 0; f < 6; ++f) {
    std::vector<uint8_t> g(n), p(n);
    for (size_t i = 0; i < n; ++i) {
      g[i] = (i * (f + 3)) % 7 < 2 ? 1 + (i + f) % 2 : 0;
      p[i] = (i * (f + 5)) % 7 < 2 ? 1 + i % 2 : 0;
    }
    gts.push_back(g);
    preds.push_back(p);
  }
  auto run = [&](int shard, int of) {
    const auto fill = [&](int f, FrameInput& in) {
      in.gt = gts[size_t(f)].data();
      in.pred = preds[size_t(f)].data();
    };
    return test::evaluate_frames(c, 6, 2, fill, shard, of);
  };

  const auto single = run(0, 1);
  const auto merged = Evaluator::merge_results({run(0, 2), run(1, 2)}, {"a", "b"}).result();
  // Merges that would count frames twice or leave some out are refused, naming the file.
  const std::vector<std::string> w{"a", "b", "c"};
  const std::vector<std::pair<std::vector<nlohmann::json>, std::string>> bad = {
      {{run(0, 2), run(0, 2)}, "b: shard 0/2 given twice"},
      {{run(0, 1), run(1, 2)}, "a: not a shard"},
      {{run(0, 2), run(1, 3)}, "b: shard 1/3 is not of the 2 shards of a"},
      {{run(0, 3), run(2, 3)}, "merge: shard 1/3 is missing"}};
  for (const auto& [rs, msg] : bad) {
    try {
      Evaluator::merge_results(rs, w);
      ADD_FAILURE() << "merged: " << msg;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(msg), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(parse_shard("0/-2"), InputError);
  EXPECT_THROW(parse_shard("2/2"), InputError);
  EXPECT_THROW(parse_shard("1/"), InputError);
  EXPECT_EQ(parse_shard("1/4"), (std::pair<size_t, size_t>{1, 4}));
  EXPECT_EQ(single.dump(), merged.dump());
  EXPECT_EQ(single.dump(), run(0, 1).dump());  // deterministic, seeded bootstrap
  EXPECT_FALSE(single["ci95"]["mIoU"].is_null());
  EXPECT_TRUE(single["bands"].contains("0-1m"));
  EXPECT_TRUE(single.contains("RayIoU@1"));
}

TEST(RayCastEdge, SimdKernelEqualsScalarAndReference) {
  // The AVX2 kernel (default) against the scalar fast path and the reference port: random grids,
  // origins inside, on voxel faces/corners, on the grid boundary and outside, axis-aligned rays
  // (zero direction components, DBL_MAX tMax) and the SparseOcc pattern; one and two grids.
  const GridSpec g = GridSpec::from_range({-4, -4, -1}, {4, 4, 1}, 0.25);
  std::vector<uint8_t> a(g.num_voxels()), b(g.num_voxels());
  uint32_t s = 7;
  for (size_t i = 0; i < a.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    a[i] = (s >> 24) < 5 ? (s >> 8) % 4 + 1 : 0;
    b[i] = (s >> 16) % 64 < 3 ? 255 : ((s >> 24) > 250 ? 2 : 0);
  }
  const std::vector<Eigen::Vector3d> o = {{0.1, 0.2, 0.3},    {0, 0, 0}, {0.25, -0.5, 0.75}, {-4, -4, -1},
                                          {3.99, 3.99, 0.99}, {4, 0, 0}, {-3.9, 3.9, -0.9},  {5, 5, 0}};
  RayPattern pat = RayPattern::sparseocc();
  for (const auto& d : {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(-1, 0, 0), Eigen::Vector3f(0, 1, 0),
                        Eigen::Vector3f(0, -1, 0), Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1)})
    pat.dirs.push_back(d);
  for (int variant = 0; variant < 4; ++variant) {
    RayCastOptions base;  // variant 1: no FMA length, 2: float32 origins, 3: both (scalar set-up)
    base.fma_length = !(variant & 1);
    base.origin_precision = (variant & 2) ? OriginPrecision::kFloat32 : OriginPrecision::kFloat64;
    const auto ra = cast_rays_reference(g, a.data(), 0, o, pat, base);
    const auto rb = cast_rays_reference(g, b.data(), 0, o, pat, base);
    for (int threads : {1, 2}) {
      for (int kernel : {0, 1, 2}) {  // scalar, AVX2, AVX-512 (falls back where the CPU lacks it)
        const bool simd = kernel > 0;
        RayCastOptions opt = base;
        opt.threads = threads;
        opt.simd = simd;
        opt.avx512 = kernel == 2;
        std::vector<RayHit> pa, pb;
        cast_rays_pair(g, a.data(), b.data(), 0, o, pat, opt, pa, pb);
        const auto sa = cast_rays(g, a.data(), 0, o, pat, opt);
        ASSERT_EQ(pa.size(), ra.size());
        for (size_t k = 0; k < ra.size(); ++k) {
          ASSERT_EQ(pa[k].label, ra[k].label) << k << " simd " << simd;
          ASSERT_EQ(std::memcmp(&pa[k].depth_m, &ra[k].depth_m, 4), 0) << k << " simd " << simd;
          ASSERT_EQ(pa[k].voxel, ra[k].voxel) << k << " simd " << simd;
          ASSERT_EQ(pa[k].entered, ra[k].entered) << k;
          ASSERT_EQ(pb[k].label, rb[k].label) << k << " simd " << simd;
          ASSERT_EQ(std::memcmp(&pb[k].depth_m, &rb[k].depth_m, 4), 0) << k << " simd " << simd;
          ASSERT_EQ(pb[k].voxel, rb[k].voxel) << k << " simd " << simd;
          ASSERT_EQ(sa[k].label, ra[k].label) << k;
          ASSERT_EQ(std::memcmp(&sa[k].depth_m, &ra[k].depth_m, 4), 0) << k;
          ASSERT_EQ(sa[k].voxel, ra[k].voxel) << k;
        }
      }
    }
  }
}

TEST(RayCastEdge, GridCornerRoundedToFloat32) {
  // The reference takes the grid corner through float32, so a corner that is no float32 value
  // must give the rows of its float32 rounding on every path (GCC 12 once dropped the rounding of
  // x and y in some inlined copies of the conversion only: fast path and reference disagreed).
  GridSpec g;
  g.dims = {40, 30, 8};
  g.voxel_m = 0.25;
  g.min_m = {-5.0 - 1.1e-7, -3.7 + 3e-8, -1.0 + 1.3e-7};
  GridSpec g32 = g;
  for (int a = 0; a < 3; ++a) g32.min_m[a] = static_cast<float>(g.min_m[a]);
  ASSERT_NE(g32.min_m.x(), g.min_m.x());
  std::vector<uint8_t> sem(g.num_voxels());
  uint32_t r = 3;
  for (auto& v : sem) {
    r = r * 1664525u + 1013904223u;
    v = (r >> 24) < 4 ? 1 + (r >> 8) % 3 : 0;
  }
  const std::vector<Eigen::Vector3d> origins = {{0.3, -0.2, 0.1}, {4.9, 3.6, 0.9}, {-6, 0, 0}};
  const RayPattern pat = RayPattern::sparseocc();
  size_t setups_differ = 0;
  for (const auto& o : origins)
    for (const auto& d : pat.dirs) {
      const RaySetup s = setup_ray(g, o, d, {}), s32 = setup_ray(g32, o, d, {});
      setups_differ += std::memcmp(&s, &s32, sizeof s) != 0;
    }
  EXPECT_EQ(setups_differ, 0u);
  const auto ref32 = cast_rays_reference(g32, sem.data(), 0, origins, pat);
  for (int path : {-1, 0, 1, 2}) {  // reference port, scalar fast path, AVX2, AVX-512
    RayCastOptions opt;
    opt.simd = path > 0;
    opt.avx512 = path == 2;
    const auto h =
        path < 0 ? cast_rays_reference(g, sem.data(), 0, origins, pat) : cast_rays(g, sem.data(), 0, origins, pat, opt);
    ASSERT_EQ(h.size(), ref32.size());
    for (size_t k = 0; k < h.size(); ++k) {
      ASSERT_EQ(h[k].voxel, ref32[k].voxel) << k << " path " << path;
      ASSERT_EQ(std::memcmp(&h[k].depth_m, &ref32[k].depth_m, 4), 0) << k << " path " << path;
    }
  }
}
