// The networks' camera path against the simulator's truth, on a simulated clip: what a camera
// model is given (the loader's images, extrinsics with the head tilt, the dataset's camera models)
// must agree with the scene the images show. Checks that a broken pipeline would fail even where
// every unit test of its parts passes (issue: networks that learn; docs/TRAINING.md):
//  - the loader's image of each camera is that camera's rendering;
//  - each pixel's true surface point (the simulator's first hit along the pixel's ray, ego frame)
//    projected through the loader's camera path lands back on that pixel;
//  - the LiDAR depth targets of the depth supervision (models/depth_supervision.h) at the
//    network's feature cells match the true depth of those cells' pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/test_util.h"
#include "core/camera.h"
#include "data/dataset.h"
#include "data/sim/simulator.h"
#include "eval/runner/frames.h"
#include "models/depth_supervision.h"
#include "models/geometry.h"
#include "models/model.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

// One home clip of 3 frames at 256 x 192 (scale 0.25 of the rig's 1024 x 768).
sim::DataConfig tiny_home() {
  return sim::DataConfig::parse(
      "name: camera_truth\nscene_type: home\nrig: rig/humanoid_head.yaml\nclasses: classes/home.yaml\n"
      "grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}\nimages: {scale: 0.25, format: png}\n"
      "seed: 42\nclips: {train: 1, val: 0, frames: 3}\n",
      "camera_truth");
}

struct PixelTruth {
  int cam = 0, u = 0, v = 0;
  Eigen::Vector3d p_ego;  ///< the true surface point, metres
  double t = 0;           ///< its distance from the camera centre, metres
};

}  // namespace

TEST(CameraTruth, ImagesAreTheRenderingsTruePointsProjectToTheirPixelsAndDepthTargetsMatch) {
  test::TempDir dir("camera_truth");
  const sim::DataConfig cfg = tiny_home();
  const fs::path root = dir.dir / "ds";
  sim::simulate_dataset(cfg, root);
  const Dataset d = Dataset::open(root);
  const std::string clip = d.meta().clips.front();
  const sim::SimClip sc = sim::rebuild_clip(root, clip);
  const sim::DataConfig pc = sim::config_from_provenance(root);
  sim::FrameSimulator fsim(sc, d.rig(), pc);
  const int f = 2;
  const sim::FrameSimulator::TrueRays tr = fsim.true_camera_rays(f);

  const std::vector<CameraSensor>& rc = d.rig().cameras;
  const int64_t W = rc[0].model.width, H = rc[0].model.height, N = int64_t(rc.size());
  runner::LoaderOptions lo;
  lo.image_size = {W, H};
  lo.need_labels = false;
  runner::FrameLoader loader(d, {clip}, lo);
  const runner::FrameSample s = loader.load(0, f);

  // The true rays come camera by camera, valid pixels in row-major order (no robot body here).
  std::vector<PixelTruth> px;
  std::vector<std::vector<double>> depth(size_t(N), std::vector<double>(size_t(W * H), -1.0));
  size_t k = 0;
  for (int n = 0; n < N; ++n) {
    ASSERT_EQ(rc[size_t(n)].model.width, W);
    const RayTable table = RayTable::build(rc[size_t(n)].model);
    for (int i = 0; i < W * H; ++i) {
      if (!table.valid[size_t(i)]) continue;
      ASSERT_LT(k, tr.t.size());
      if (tr.t[k] > 0) {
        PixelTruth p{n, int(i % W), int(i / W), (tr.origin[k] + tr.t[k] * tr.dir[k]).cast<double>(), double(tr.t[k])};
        px.push_back(p);
        depth[size_t(n)][size_t(i)] = p.t;
      }
      ++k;
    }
  }
  ASSERT_EQ(k, tr.t.size());
  ASSERT_GT(px.size(), size_t(N * W * H / 2));

  // 0. The loader's image of each camera is the simulator's rendering of that camera.
  const sim::FrameSimulator::Output rendered = fsim.frame(f);
  for (int n = 0; n < N; ++n)
    EXPECT_TRUE(torch::equal(s.images[n], models::image_to_tensor(rendered.images[size_t(n)], W, H)))
        << rc[size_t(n)].name;

  // 1. Through the loader's camera path, each true point lands on its own pixel.
  torch::Tensor pts = torch::empty({1, int64_t(px.size()), 3}, torch::kDouble);
  for (size_t q = 0; q < px.size(); ++q)
    for (int a = 0; a < 3; ++a) pts[0][int64_t(q)][a] = px[q].p_ego[a];
  std::vector<CameraModel> cams;
  for (const auto& c : rc) cams.push_back(c.model);
  const torch::Tensor T = s.T_ego_from_cam.unsqueeze(0);
  const models::CameraProjection pr =
      models::project_to_cameras(pts, cams, T, {}, W, H, models::ProjectionMode::kDistortionAware);
  const auto uv = pr.uv.accessor<double, 4>();
  const auto valid = pr.valid.accessor<bool, 3>();
  double worst = 0;
  size_t landed = 0;
  for (size_t q = 0; q < px.size(); ++q) {
    const PixelTruth& p = px[q];
    if (!valid[0][p.cam][int64_t(q)]) continue;  // the image's outermost half pixel
    ++landed;
    worst = std::max(worst, std::hypot(uv[0][p.cam][int64_t(q)][0] - p.u, uv[0][p.cam][int64_t(q)][1] - p.v));
  }
  EXPECT_GT(landed, px.size() * 99 / 100);
  EXPECT_LT(worst, 0.05) << "pixels: the loader's camera path does not see what the image shows";

  // 2. The depth supervision's LiDAR targets at stride-8 feature cells, against the true depth of
  //    the cell's pixel (u = j (W - 1) / (fW - 1), as the LSS frustum).
  const int64_t fW = W / 8, fH = H / 8;
  const models::DepthBins bins;  // 0.3 m + 0.5 m steps, 28 bins
  const torch::Tensor target = models::lidar_depth_bins({s.points}, {}, cams, T, {}, W, H, fW, fH, bins,
                                                        models::ProjectionMode::kDistortionAware);
  const auto tg = target.accessor<int64_t, 3>();
  size_t cells = 0, within_bin = 0;
  for (int n = 0; n < N; ++n)
    for (int64_t i = 0; i < fH; ++i)
      for (int64_t j = 0; j < fW; ++j) {
        if (tg[n][i][j] == 0) continue;
        const int u = int(std::lround(double(j) * double(W - 1) / double(fW - 1)));
        const int v = int(std::lround(double(i) * double(H - 1) / double(fH - 1)));
        const double t = depth[size_t(n)][size_t(v * W + u)];
        if (t < 0) continue;
        ++cells;
        const double centre = bins.min_m + double(tg[n][i][j] - 1) * bins.step_m;
        if (std::abs(centre - t) <= bins.step_m) ++within_bin;
      }
  std::printf(
      "camera truth: %zu of %zu true points on their pixel (worst %.4f px); LiDAR depth targets within one "
      "bin of the true depth: %zu of %zu cells\n",
      landed, px.size(), worst, within_bin, cells);
  ASSERT_GT(cells, size_t(50));
  EXPECT_GT(double(within_bin), 0.85 * double(cells));  // 93 % measured: the rest are edges and parallax
}
