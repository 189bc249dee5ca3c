// The whole pipeline on hand-built clips whose answer is known: a box moving past a static wall
// while the ego walks, bad input, special posture, odometry poses, labels.npz through numpy.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/occupancy.h"
#include "data/annotate/annotate.h"
#include "scene_util.h"

using namespace hocc;
using namespace hocc::annotate;
using test::SimObject;
using test::SimScene;

namespace {

constexpr uint8_t kPed = 1, kChair = 3, kWall = 6;

// Ego walking +x at 1 m/s; a wall ahead; a pedestrian crossing at 4 m/s between them.
SimScene wall_and_walker() {
  SimScene s;
  s.ego0 = {-0.5, 0, 0};
  s.ego_velocity = {1.0, 0, 0};
  s.frames = 10;
  s.objects.push_back({{3.15, 0, -0.3}, {0, 0, 0}, {0.2, 6.9, 2.3}, kWall, 0});
  // Sizes keep the faces off voxel boundaries so that the expected voxels are unambiguous.
  s.objects.push_back({{1.55, -2.0, -0.65}, {0, 4.0, 0}, {0.46, 0.46, 1.56}, kPed, 7});
  return s;
}

struct Annotated {
  ClipReport report;
  std::map<size_t, OccupancyFrame> frames;
};

Annotated run(const std::filesystem::path& root, AnnotateOptions opt = {}) {
  const Dataset ds = Dataset::open(root);
  Annotated a;
  std::mutex m;
  a.report = annotate_clip(ds, "c0", opt, [&](size_t f, const OccupancyFrame& o) {
    std::lock_guard<std::mutex> lk(m);
    a.frames[f] = o;
  });
  return a;
}

// Ego-frame box of frame f of object `ob`, as a test on voxel centres grown by `grow` metres.
bool in_box(const SimScene& s, const SimObject& ob, int f, const Eigen::Vector3d& p_ego, double grow) {
  const Eigen::Vector3d c = ob.center(f * s.dt) - s.ego(f * s.dt);
  return ((p_ego - c).cwiseAbs() - 0.5 * ob.size).maxCoeff() <= grow;
}

}  // namespace

TEST(Pipeline, MovingBoxPastStaticWall) {
  const auto root = test::temp_dir("wall");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.write(root, test::test_rig(), g);
  AnnotateOptions opt;
  opt.camera_stride = 1;
  const Annotated a = run(root, opt);
  ASSERT_EQ(a.frames.size(), size_t(s.frames));
  EXPECT_EQ(a.report.frames_written, size_t(s.frames));
  EXPECT_EQ(a.report.objects, 1u);
  EXPECT_GT(a.report.points_dynamic, 1000u);
  EXPECT_TRUE(a.report.warnings.empty());
  for (int f = 0; f < s.frames; ++f) {
    const auto& sem = a.frames.at(f).semantics;
    ASSERT_EQ(sem.size(), g.num_voxels());
    // The wall is complete in every frame: every wall voxel seen in any frame, also those
    // hidden behind the walker in this one.
    const auto wall_expected = test::expected_voxels(s, g, {0}, f);
    const auto wall = test::voxels_with(sem, kWall);
    EXPECT_GT(wall_expected.size(), 1500u);
    EXPECT_GE(test::iou(wall_expected, wall), 0.995) << "frame " << f;
    // The walker appears at its pose of this frame, with all it showed over the clip, and nowhere else.
    const auto ped_expected = test::expected_voxels(s, g, {1}, f);
    const auto ped = test::voxels_with(sem, kPed);
    EXPECT_GT(ped.size(), 100u);
    EXPECT_GE(test::iou(ped_expected, ped), 0.98) << "frame " << f;
    size_t outside = 0, other = 0;
    for (size_t v = 0; v < sem.size(); ++v) {
      if (sem[v] != kPed && sem[v] != kWall && sem[v] != 0) ++other;
      if (sem[v] != kPed) continue;
      const int i = int(v / (g.dims.y() * g.dims.z())), j = int(v / g.dims.z() % g.dims.y()), k = int(v % g.dims.z());
      outside += !in_box(s, s.objects[1], f, g.center(i, j, k), 0.1);
    }
    EXPECT_EQ(outside, 0u) << "smear in frame " << f;
    EXPECT_EQ(other, 0u);
    // Instances (RayPQ): every walker voxel carries its box id, every other voxel none.
    const auto& inst = a.frames.at(f).instances;
    ASSERT_EQ(inst.size(), sem.size());
    size_t wrong = 0;
    for (size_t v = 0; v < sem.size(); ++v) wrong += inst[v] != (sem[v] == kPed ? 7 : 0);
    EXPECT_EQ(wrong, 0u) << "frame " << f;
    // More of the walker than one sweep shows: its accumulation over the clip is pasted.
    size_t own_sweep = 0;
    std::set<size_t> own;
    for (const auto& h : s.hits)
      if (h.frame == f && h.object == 1) {
        auto vx = g.voxel_of(h.p_world - s.ego(f * s.dt));
        if (vx) own.insert(g.flat(vx->x(), vx->y(), vx->z()));
      }
    own_sweep = own.size();
    EXPECT_GT(ped.size(), own_sweep) << "frame " << f;
  }
}

TEST(Pipeline, MasksOnTheWallScene) {
  const auto root = test::temp_dir("masks");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.write(root, test::test_rig(), g);
  AnnotateOptions opt;
  opt.camera_stride = 1;
  const Annotated a = run(root, opt);
  for (int f = 0; f < s.frames; ++f) {
    const OccupancyFrame& o = a.frames.at(f);
    const Eigen::Vector3d ego = s.ego(f * s.dt);
    // Every voxel holding a return of this sweep was observed by it.
    size_t hit_voxels = 0, unmarked = 0;
    for (const auto& h : s.hits) {
      if (h.frame != f) continue;
      auto v = g.voxel_of(h.p_world - ego);
      if (!v) continue;
      ++hit_voxels;
      const bool um = !o.mask_lidar[g.flat(v->x(), v->y(), v->z())];
      unmarked += um;
    }
    EXPECT_GT(hit_voxels, 1000u);
    EXPECT_EQ(unmarked, 0u) << "frame " << f;
    // Nothing behind the wall is observed by either sensor.
    size_t behind = 0, behind_seen_l = 0, behind_seen_c = 0, wall = 0, wall_seen_c = 0;
    for (int i = 0; i < g.dims.x(); ++i)
      for (int j = 0; j < g.dims.y(); ++j)
        for (int k = 0; k < g.dims.z(); ++k) {
          const Eigen::Vector3d c = g.center(i, j, k) + ego;  // world
          const size_t v = g.flat(i, j, k);
          if (c.x() > 3.4 && std::abs(c.y()) < 2.0 && c.z() > -1.0 && c.z() < 0.5) {
            ++behind;
            behind_seen_l += o.mask_lidar[v];
            behind_seen_c += o.mask_camera[v];
          }
          if (o.semantics[v] == kWall && std::abs(c.y()) < 1.5 && c.z() > -0.8 && c.z() < 0.6) {
            ++wall;
            wall_seen_c += o.mask_camera[v];
          }
        }
    EXPECT_GT(behind, 100u);
    EXPECT_EQ(behind_seen_l, 0u) << "frame " << f;
    EXPECT_EQ(behind_seen_c, 0u) << "frame " << f;
    // The camera sees the wall's front except where the walker hides it.
    const double walker_y = s.objects[1].center(f * s.dt).y();
    EXPECT_GT(double(wall_seen_c), (std::abs(walker_y) >= 1.5 ? 0.8 : 0.4) * wall) << "frame " << f;
    // Free space straight ahead is seen by the camera.
    const auto ahead = *g.voxel_of({0.55, 0.0, 0.0});
    const size_t va = g.flat(ahead.x(), ahead.y(), ahead.z());
    EXPECT_EQ(o.semantics[va], 0);
    EXPECT_EQ(o.mask_camera[va], 1);
  }
}

TEST(Pipeline, LabelsNpzRoundTripThroughNumpy) {
  const auto root = test::temp_dir("numpy");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 3;
  s.write(root, test::test_rig(), g);
  const Annotated a = run(root);
  const Dataset ds = Dataset::open(root);
  const auto path = ds.labels_path("c0", "000001");
  ASSERT_TRUE(std::filesystem::exists(path));
  const OccupancyFrame& o = a.frames.at(1);
  // Our own reader gives back what was written.
  const OccupancyFrame back = read_occupancy(path, g.dims, true);
  EXPECT_EQ(back.semantics, o.semantics);
  EXPECT_EQ(back.mask_lidar, o.mask_lidar);
  EXPECT_EQ(back.mask_camera, o.mask_camera);
  // numpy reads dtype, shape, x-major order and the counts.
  const auto i = g.voxel_of({2.65 - 0.1 + 0.0, 0.05, 0.05});  // some voxel: check one element
  size_t nw = 0, nl = 0, nc = 0;
  for (size_t v = 0; v < o.size(); ++v) {
    nw += o.semantics[v] == kWall;
    nl += o.mask_lidar[v];
    nc += o.mask_camera[v];
  }
  const size_t probe = g.flat(i->x(), i->y(), i->z());
  const auto script = root / "check.py";
  std::ofstream(script) << "import numpy as np, sys\n"
                        << "d = np.load(sys.argv[1])\n"
                        << "s, l, c = d['semantics'], d['mask_lidar'], d['mask_camera']\n"
                        << "assert s.dtype == np.uint8 and l.dtype == np.bool_ and c.dtype == np.bool_\n"
                        << "assert s.shape == (" << g.dims.x() << ", " << g.dims.y() << ", " << g.dims.z() << ")\n"
                        << "assert l.shape == s.shape and c.shape == s.shape\n"
                        << "assert int((s == 6).sum()) == " << nw << "\n"
                        << "assert int(l.sum()) == " << nl << " and int(c.sum()) == " << nc << "\n"
                        << "assert int(s[" << i->x() << ", " << i->y() << ", " << i->z()
                        << "]) == " << int(o.semantics[probe]) << "\n"
                        << "print('ok')\n";
  const std::string cmd =
      "/usr/bin/python3 " + script.string() + " " + path.string() + " > " + (root / "py.out").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(root / "py.out");
}

TEST(Pipeline, EmptyFrameAndOutOfRangePointsAreWarnedAndSkipped) {
  const auto root = test::temp_dir("bad");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 4;
  s.write(root, test::test_rig(), g, Transform::Identity(), [](int f, LidarSweep& sw) {
    if (f == 1) sw = LidarSweep{};  // no points at all
    if (f == 2) {                   // a "no return" zero point and a far outlier
      sw.push_back({0, 0, 0}, 0, 0, 0, 6, 0);
      sw.push_back({500, 0, 0}, 0, 0, 0, 6, 0);
    }
  });
  const Annotated a = run(root);
  ASSERT_EQ(a.frames.size(), 4u);
  ASSERT_EQ(a.report.warnings.size(), 2u);
  EXPECT_NE(a.report.warnings[0].find("c0/000001: no LiDAR points"), std::string::npos) << a.report.warnings[0];
  EXPECT_NE(a.report.warnings[1].find("c0/000002: dropped 2 points"), std::string::npos) << a.report.warnings[1];
  EXPECT_EQ(a.report.points_out_of_range, 2u);
  // The empty frame still has the wall (from the other frames) and an empty LiDAR mask.
  const OccupancyFrame& o = a.frames.at(1);
  EXPECT_GT(test::voxels_with(o.semantics, kWall).size(), 1000u);
  size_t nl = 0;
  for (uint8_t m : o.mask_lidar) nl += m;
  EXPECT_EQ(nl, 0u);
}

TEST(Pipeline, BoxChangingClassIsAnInputErrorNamingClipAndFrame) {
  const auto root = test::temp_dir("cls");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 3;
  s.write(root, test::test_rig(), g);
  {  // frame 2 says the walker is a robot
    const Dataset ds = Dataset::open(root);
    auto boxes = ds.read_boxes("c0", "000002");
    boxes[0].class_id = 2;
    // Rewrite boxes.json of that frame with the same JSON layout.
    std::ofstream o(root / "c0" / "000002" / "boxes.json");
    o << "{\"boxes\": [{\"id\": 7, \"class_id\": 2, \"center_m\": [" << boxes[0].center_m.x() << ", "
      << boxes[0].center_m.y() << ", " << boxes[0].center_m.z() << "], \"size_m\": [0.5, 0.5, 1.6], \"yaw_rad\": 0}]}";
  }
  const Dataset ds = Dataset::open(root);
  try {
    annotate_clip(ds, "c0", {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c0/000002: box 7 has class 2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(ds.has_labels("c0", "000000"));  // nothing written before the error
}

TEST(Pipeline, BadBoxSizeIsRejectedWithItsFile) {
  const auto root = test::temp_dir("size");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 2;
  s.write(root, test::test_rig(), g);
  std::ofstream(root / "c0" / "000001" / "boxes.json") << "{\"boxes\": [{\"id\": 7, \"class_id\": 1, \"center_m\": [1, "
                                                          "0, 0], \"size_m\": [0.5, 0, 1.6], \"yaw_rad\": 0}]}";
  const Dataset ds = Dataset::open(root);
  try {
    annotate_clip(ds, "c0", {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c0/000001/boxes.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("size_m"), std::string::npos) << e.what();
  }
}

TEST(Pipeline, SpecialPostureKeepsOtherObjectsInTheBoxStatic) {
  // A pedestrian sitting on a chair: their box holds the chair too. With special_posture only the
  // pedestrian-labelled points follow the box; the chair stays where it is.
  const auto root = test::temp_dir("posture");
  const GridSpec g = test::small_grid();
  SimScene s;
  s.frames = 6;
  s.objects.push_back({{2.04, 0.04, -1.06}, {0, 0, 0}, {0.46, 0.46, 0.76}, kChair, 0});      // the chair
  s.objects.push_back({{2.04, 0.04, -0.36}, {0, 0, 0}, {0.26, 0.36, 0.56}, kPed, 3, true});  // sitting person
  s.write(root, test::test_rig(), g);
  // The box reaches down over the chair.
  for (int f = 0; f < s.frames; ++f) {
    char id[16];
    std::snprintf(id, sizeof id, "%06d", f);
    std::ofstream(root / "c0" / id / "boxes.json")
        << "{\"boxes\": [{\"id\": 3, \"class_id\": 1, \"center_m\": [2.04, 0.04, -0.75], \"size_m\": [0.6, 0.6, 1.5], "
           "\"yaw_rad\": 0, \"special_posture\": true}]}";
  }
  const Annotated a = run(root);
  uint64_t chair_points = 0, ped_points = 0;
  for (const auto& h : s.hits) (h.object == 0 ? chair_points : ped_points)++;
  EXPECT_EQ(a.report.points_dynamic, ped_points);
  EXPECT_EQ(a.report.points_static, chair_points);
  const auto& sem = a.frames.at(3).semantics;
  // Voxels holding both chair and person points go to the majority; compare the others.
  auto chair = test::expected_voxels(s, g, {0}, 3), ped = test::expected_voxels(s, g, {1}, 3);
  auto got_chair = test::voxels_with(sem, kChair), got_ped = test::voxels_with(sem, kPed);
  size_t mixed = 0;
  for (size_t v : std::set<size_t>(chair)) {
    if (!ped.count(v)) continue;
    ++mixed;
    EXPECT_TRUE(sem[v] == kChair || sem[v] == kPed);
    for (auto* set : {&chair, &ped, &got_chair, &got_ped}) set->erase(v);
  }
  EXPECT_LT(mixed, 20u);
  EXPECT_GT(chair.size(), 20u);
  EXPECT_GT(ped.size(), 20u);
  EXPECT_GE(test::iou(chair, got_chair), 0.99);
  EXPECT_GE(test::iou(ped, got_ped), 0.99);
}

TEST(Pipeline, OdometryPosesAreUsedWhenAsked) {
  const auto root = test::temp_dir("odom");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 4;
  // Odometry in another world frame (a whole-voxel offset): the ground truth must not change.
  s.write(root, test::test_rig(), g, Transform(Eigen::Translation3d(10.0, -20.0, 0.0)));
  AnnotateOptions gt, od;
  od.poses = PoseSource::kOdometry;
  gt.write_labels = od.write_labels = false;
  const Annotated A = run(root, gt), B = run(root, od);
  for (int f = 0; f < s.frames; ++f) EXPECT_EQ(A.frames.at(f).semantics, B.frames.at(f).semantics);
  EXPECT_FALSE(Dataset::open(root).has_labels("c0", "000000"));
  EXPECT_THROW(parse_pose_source("slam"), InputError);
}

TEST(Pipeline, DeterministicAcrossThreadCounts) {
  const auto root = test::temp_dir("det");
  const GridSpec g = test::small_grid();
  SimScene s = wall_and_walker();
  s.frames = 5;
  s.write(root, test::test_rig(), g);
  AnnotateOptions one, two;
  one.threads = 1;
  two.threads = 3;
  one.write_labels = two.write_labels = false;
  const Annotated A = run(root, one), B = run(root, two);
  for (int f = 0; f < s.frames; ++f) {
    EXPECT_EQ(A.frames.at(f).semantics, B.frames.at(f).semantics);
    EXPECT_EQ(A.frames.at(f).mask_lidar, B.frames.at(f).mask_lidar);
    EXPECT_EQ(A.frames.at(f).mask_camera, B.frames.at(f).mask_camera);
  }
}
