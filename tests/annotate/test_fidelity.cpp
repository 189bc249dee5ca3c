// Fidelity counts on hand-made arrays, and (when the simulator is built) the whole chain
// simulate -> annotate -> compare with the true surfaces on a 3-frame clip of the quick config.
#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "data/annotate/annotate.h"
#include "data/annotate/fidelity.h"
#include "scene_util.h"

#if HOCC_ANNOTATE_WITH_SIM
#include "data/sim/simulator.h"
#include "common/paths.h"
#endif

using namespace hocc;
using namespace hocc::annotate;

TEST(Fidelity, CountsAndIoUs) {
  const ClassSet cs = ClassSet::load(test::home_classes());
  FidelityStats s(cs);
  // 8 voxels: truth / annotation / camera mask.
  //   v0 wall/wall/1  v1 wall/free/1  v2 free/wall/0  v3 chair/wall/1
  //   v4 chair/chair/0  v5 free/free/1  v6 floor/floor/1  v7 floor/255/0
  OccupancyFrame a;
  a.dims = {2, 2, 2};
  const std::vector<uint8_t> truth = {6, 6, 0, 3, 3, 0, 5, 5};
  a.semantics = {6, 0, 6, 6, 3, 0, 5, 255};
  a.mask_camera = {1, 1, 0, 1, 0, 1, 1, 0};
  a.mask_lidar.assign(8, 0);
  s.add(truth, a);
  EXPECT_EQ(s.frames, 1u);
  EXPECT_EQ(s.true_occupied, 6u);
  EXPECT_EQ(s.never_observed, 1u);  // v1
  EXPECT_EQ(s.outside_camera, 2u);  // v4, v7
  // wall: tp v0; fp v2, v3; fn v1 -> 1/4. chair: tp v4, fn v3 -> 1/2. floor: tp v6, fn v7 -> 1/2.
  EXPECT_DOUBLE_EQ(s.class_iou(6, false), 0.25);
  EXPECT_DOUBLE_EQ(s.class_iou(3, false), 0.5);
  EXPECT_DOUBLE_EQ(s.class_iou(5, false), 0.5);
  EXPECT_TRUE(std::isnan(s.class_iou(9, false)));
  EXPECT_DOUBLE_EQ(s.miou(false), (0.25 + 0.5 + 0.5) / 3);
  // Geometric: tp v0 v3 v4 v6 v7, fp v2, fn v1 -> 5/7.
  EXPECT_DOUBLE_EQ(s.geometric_iou(false), 5.0 / 7);
  // In mask_camera (v0 v1 v3 v5 v6): wall tp v0, fp v3, fn v1 -> 1/3; geometric tp v0 v3 v6, fn v1 -> 3/4.
  EXPECT_DOUBLE_EQ(s.class_iou(6, true), 1.0 / 3);
  EXPECT_DOUBLE_EQ(s.geometric_iou(true), 0.75);
  FidelityStats twice(cs);
  twice.merge(s);
  twice.merge(s);
  EXPECT_EQ(twice.frames, 2u);
  EXPECT_DOUBLE_EQ(twice.class_iou(6, false), 0.25);
  const auto j = twice.to_json();
  EXPECT_EQ(j["all_voxels"]["classes"]["wall"]["tp"].get<uint64_t>(), 2u);
  EXPECT_TRUE(j["all_voxels"]["classes"]["plant"]["iou"].is_null());
  EXPECT_NE(fidelity_markdown(twice, "t").find("| wall | 25.0 | 33.3 |"), std::string::npos);
}

TEST(Fidelity, UnavailableOnAHandMadeDataset) {
  const auto root = test::temp_dir("fid_none");
  test::SimScene s;
  s.frames = 2;
  s.objects.push_back({{2.05, 0.05, -1.05}, {0, 0, 0}, {0.46, 0.46, 0.76}, 3, 0});
  s.write(root, test::test_rig(), test::small_grid());
  const Dataset ds = Dataset::open(root);
  annotate_clip(ds, "c0", {});
  // Not made by hocc simulate (or no simulator in this build): a clear InputError.
  EXPECT_THROW(measure_fidelity(ds, "c0", {}), InputError);
}

#if HOCC_ANNOTATE_WITH_SIM
TEST(Fidelity, SimulatedClipIsCloseToTheTrueSurfaces) {
  std::string text = read_file(std::filesystem::path(hocc::test::source_dir()) / "configs/data/home_quick.yaml");
  const auto at = text.find("clips:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at, "clips: {train: 1, val: 0, frames: 4}");
  const sim::DataConfig cfg = sim::DataConfig::parse(text, "home_quick (4 frames)");
  const auto root = test::temp_dir("fid_sim");
  sim::simulate_dataset(cfg, root);
  const Dataset ds = Dataset::open(root);
  const std::string clip = ds.meta().clips.at(0);
  const ClipReport r = annotate_clip(ds, clip, {});
  EXPECT_EQ(r.frames_written, 4u);
  FidelityOptions fo;
  fo.frame_stride = 3;  // frames 0 and 3
  const FidelityStats st = measure_fidelity(ds, clip, fo);
  EXPECT_EQ(st.frames, 2u);
  EXPECT_GT(st.true_occupied, 10000u);
  // Four frames see only part of a home (and surface sampling counts hidden faces too), so much
  // stays unobserved; inside mask_camera the annotation must agree with the truth (measured:
  // geometric 0.46, mIoU 0.60; a one-voxel misalignment drops both below 0.2).
  EXPECT_GT(st.geometric_iou(true), 0.35) << fidelity_markdown(st, "sim");
  EXPECT_GT(st.miou(true), 0.45) << fidelity_markdown(st, "sim");
  EXPECT_GT(st.class_iou(ds.classes().id_of("floor"), true), 0.5) << fidelity_markdown(st, "sim");
  EXPECT_LT(st.never_observed, st.true_occupied);
  // Visibility masks against the rays traced through the exact scene (measured on two quick val
  // clips, every 6th frame: mask_lidar recall 0.988 / precision 0.980; mask_camera 0.745 / 0.902;
  // the mask_camera procedure on the true voxels 0.783 / 1.000, the definition's ceiling).
  const std::string md = fidelity_markdown(st, "sim");
  EXPECT_EQ(st.vis_frames, 2u);
  EXPECT_GT(st.mask_recall(1), 0.95) << md;
  EXPECT_GT(st.mask_precision(1), 0.90) << md;
  // Run on the true voxels, the procedure stops at or before each true surface: if the traced
  // rays and the voxels were misaligned (frames, poses), rays would pass surfaces.
  EXPECT_GT(st.mask_precision(2), 0.99) << md;
  EXPECT_GT(st.mask_recall(2), 0.6) << md;
  EXPECT_GT(st.mask_recall(0), 0.85 * st.mask_recall(2)) << md;
  EXPECT_GT(st.mask_precision(0), 0.80) << md;
}
#endif
