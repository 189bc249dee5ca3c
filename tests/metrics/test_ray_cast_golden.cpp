// Per-ray rows of the exact caster against the reference rows (intermediate.npz), every case.
#include <gtest/gtest.h>

#include "golden_util.h"
#include "metrics/ray_cast.h"

using namespace hocc;
using namespace hocc::metrics;
using hocc::test::ref_dir;

namespace {

struct Case {
  std::string name;
  GridSpec grid;
  uint8_t free_id;
};

// Compares rows (label, depth, ...) with stride `cols`; returns the number of mismatching rows.
size_t compare_rows(const std::vector<RayHit>& hits, const NpyArray& ref, size_t cols, const std::string& what) {
  EXPECT_EQ(ref.shape[0], hits.size()) << what;
  const float* r = ref.data<float>();
  size_t bad = 0;
  for (size_t k = 0; k < std::min(hits.size(), ref.shape[0]); ++k) {
    const float lab = r[k * cols], dep = r[k * cols + 1];
    if (static_cast<float>(hits[k].label) != lab || hits[k].depth_m != dep) {
      if (bad < 5)
        ADD_FAILURE() << what << " row " << k << ": got (" << int(hits[k].label) << ", " << hits[k].depth_m
                      << ") expected (" << lab << ", " << dep << ")";
      ++bad;
    }
  }
  return bad;
}

void run_case(const Case& c, bool reference_port, bool fma = true, bool simd = true, bool avx512 = true) {
  const auto dir = ref_dir() / c.name;
  const Npz in = read_npz(dir / "inputs.npz");
  const Npz mid = read_npz(dir / "intermediate.npz");
  const RayPattern pat = RayPattern::sparseocc();
  if (mid.count("lidar_rays")) {
    const NpyArray& lr = mid.at("lidar_rays");
    ASSERT_EQ(lr.shape[0], pat.dirs.size());
    const float* d = lr.data<float>();
    for (size_t r = 0; r < pat.dirs.size(); ++r)
      for (int a = 0; a < 3; ++a) ASSERT_EQ(pat.dirs[r][a], d[3 * r + a]) << "ray " << r;
  }
  const NpyArray& gt = in.at("sem_gt");
  const NpyArray& pr = in.at("sem_pred");
  RayCastOptions opt;
  opt.fma_length = fma;
  opt.simd = simd;
  opt.avx512 = avx512;
  for (size_t s = 0; s < gt.shape[0]; ++s) {
    const auto g = test::sample_u8(gt, s), p = test::sample_u8(pr, s);
    const auto origins = test::origins_of(in, s);
    const NpyArray& rg = mid.at("pcd_gt_" + std::to_string(s));
    const NpyArray& rp = mid.at("pcd_pred_" + std::to_string(s));
    const size_t cols = rg.shape[1];
    std::vector<RayHit> hg, hp;
    if (reference_port) {
      hg = cast_rays_reference(c.grid, g.data(), c.free_id, origins, pat, opt);
      hp = cast_rays_reference(c.grid, p.data(), c.free_id, origins, pat, opt);
    } else {
      cast_rays_pair(c.grid, g.data(), p.data(), c.free_id, origins, pat, opt, hg, hp);
    }
    EXPECT_EQ(compare_rows(hg, rg, cols, c.name + " gt sample " + std::to_string(s)), 0u);
    EXPECT_EQ(compare_rows(hp, rp, cols, c.name + " pred sample " + std::to_string(s)), 0u);
  }
}

const Case kFull{"rayiou_occ3d_full", GridSpec::occ3d(), 17};
const Case kSmall{"rayiou_occ3d_small", GridSpec::from_range({-8, -8, -1.6}, {8, 8, 1.6}, 0.4), 17};
const Case kOpenOcc{"rayiou_openocc_challenge", GridSpec::occ3d(), 16};

}  // namespace

TEST(RayCastGolden, FastPathOcc3dFull) { run_case(kFull, false); }
TEST(RayCastGolden, FastPathOcc3dSmall) { run_case(kSmall, false); }
TEST(RayCastGolden, FastPathOpenOcc) { run_case(kOpenOcc, false); }
TEST(RayCastGolden, Avx2FastPathOcc3dFull) { run_case(kFull, false, true, true, false); }
TEST(RayCastGolden, Avx2FastPathOcc3dSmall) { run_case(kSmall, false, true, true, false); }
TEST(RayCastGolden, ScalarFastPathOcc3dFull) { run_case(kFull, false, true, false); }
TEST(RayCastGolden, ScalarFastPathOcc3dSmall) { run_case(kSmall, false, true, false); }
TEST(RayCastGolden, ReferencePortOcc3dFull) { run_case(kFull, true); }
TEST(RayCastGolden, ReferencePortOcc3dSmall) { run_case(kSmall, true); }
