// Rig coverage against geometry worked out by hand: where a level head rig first sees the floor,
// a camera looking straight down, the overlap of neighbouring cameras, what the body hides, and
// that the figures are deterministic and bad input names its field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/rig.h"
#include "data/rig/coverage.h"
#include "data/rig/coverage_output.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;
using namespace hocc::rig;

namespace {

Rig shipped_rig(const std::string& name) {
  return Rig::load(fs::path(hocc::test::source_dir()) / "configs/rig" / name);
}

const PoseCoverage& pose(const RigCoverage& rc, const std::string& name) {
  for (const auto& p : rc.poses)
    if (p.pose == name) return p;
  throw std::runtime_error("no pose " + name);
}

/// A rig of one pinhole camera 90 x 90 deg at the head, looking straight down.
Rig down_camera_rig() {
  const std::string yaml =
      "name: down\ncameras:\n  - name: down\n    model: pinhole\n    width: 200\n    height: 200\n"
      "    fov_deg: [90, 90]\n    T_ego_from_cam: {translation_m: [0, 0, 0], rpy_deg: [0, 90, 0]}\n"
      "lidar:\n  beams_deg: {min: -52, max: 7, count: 40}\n  T_ego_from_lidar: {translation_m: [0, 0, 0.12], "
      "rpy_deg: [0, 0, 0]}\n";
  return Rig::from_config(ConfigNode::parse(yaml, "down.yaml"));
}

}  // namespace

// A level head 1.45 m above the floor: the cameras' 92 deg vertical field reaches 46 deg down, so
// the floor is first seen 1.45 / tan 46 deg (+ the 8 cm ring) ahead; the LiDAR's lowest beam
// (-52 deg, 0.12 m above the head) meets it at 1.57 / tan 52 deg = 1.23 m. Nothing nearer.
TEST(RigCoverage, LevelHeadRigSeesTheFloorWhereItsFieldsOfViewReachIt) {
  const RigCoverage rc =
      measure_rig_coverage(shipped_rig("humanoid_head.yaml"), {}, CoverageWorld::flat_floor(1.45), CoverageOptions{});
  ASSERT_EQ(rc.poses.size(), 1u);
  const PoseCoverage& p = rc.poses.front();
  EXPECT_EQ(p.pose, "none");
  EXPECT_NEAR(p.camera_floor_min_m, 1.45 / std::tan(46 * kPi / 180) + 0.08, 0.05);
  EXPECT_NEAR(p.lidar_floor_min_m, 1.57 / std::tan(52 * kPi / 180), 0.01);
  ASSERT_EQ(p.floor.size(), 3u);
  EXPECT_EQ(p.floor[1].camera, 0.0);  // within 1 m: blind
  EXPECT_EQ(p.floor[1].lidar, 0.0);
  // Within 2 m the cameras see the ring beyond ~1.5 m: (4 - 1.5^2) / 4 of the disc, give or take cells.
  EXPECT_NEAR(p.floor[2].camera, (4 - 1.49 * 1.49) / 4, 0.04);
  EXPECT_GT(p.grid_camera, 0.98);
  EXPECT_GT(p.grid_camera2, 0.9);  // neighbours overlap 58 deg
  EXPECT_GT(p.grid_lidar, 0.3);
  EXPECT_LT(p.grid_lidar, p.grid_camera);
  EXPECT_EQ(p.lidar_beams_on_body, 0.0);
  for (const auto& c : p.cameras) EXPECT_EQ(c.body_pixels, 0.0) << c.name;
}

// Straight down, 90 x 90 deg from 1.45 m: the floor seen is the square of half side 1.45 m under
// the head, so every cell within 1 m and none beyond 2.05 m; the grid seen is the frustum's volume.
TEST(RigCoverage, DownwardCameraSeesTheSquareBelowIt) {
  CoverageOptions opt;
  opt.floor_radii_m = {1.0, 1.45, 3.0};
  const RigCoverage rc = measure_rig_coverage(down_camera_rig(), {}, CoverageWorld::flat_floor(1.45), opt);
  const PoseCoverage& p = rc.poses.front();
  EXPECT_EQ(p.floor[0].camera, 1.0);
  EXPECT_NEAR(p.floor[1].camera, 1.0, 0.03);                          // the square's inscribed disc
  EXPECT_NEAR(p.floor[2].camera, 4 * 1.45 * 1.45 / (kPi * 9), 0.03);  // the square's area in a 3 m disc
  EXPECT_NEAR(p.camera_floor_min_m, 0.0, 0.05);
  // The frustum from the head down to the grid's floor (1.5 m): a pyramid of height 1.5 and half
  // side 1.5, 4 * 1.5^3 / 3 = 4.5 m^3, in a grid of 20 x 20 x 2.4 = 960 m^3.
  EXPECT_NEAR(p.grid_camera, 4.5 / 960, 0.0015);
  EXPECT_TRUE(rc.overlaps.empty());
}

TEST(RigCoverage, NeighbouringCamerasOverlapByTheFieldOfViewLessTheirSpacing) {
  const auto six = camera_overlaps(shipped_rig("humanoid_head.yaml"));
  ASSERT_EQ(six.size(), 6u);
  for (const auto& o : six) {
    EXPECT_NEAR(o.horizon_deg, 118 - 60, 0.2) << o.a << "/" << o.b;
    EXPECT_GT(o.share_a, 0.4);
    EXPECT_NEAR(o.center_row_px, 472, 10);
  }
  const auto four = camera_overlaps(shipped_rig("humanoid_head_4cam.yaml"));
  ASSERT_EQ(four.size(), 4u);
  for (const auto& o : four) EXPECT_NEAR(o.horizon_deg, 118 - 90, 0.2) << o.a << "/" << o.b;
}

// The body's shoulders catch the lowest beams, the carried box fills the bottom of the front
// camera and hides floor that the bare rig sees; the body is drawn where it stands.
TEST(RigCoverage, TheBodyHidesWhatItShouldAndLeavesTheRestAlone) {
  const auto poses = select_poses(sim::EgoBodyParams{}, {"walk", "carry", "reach"});
  const RigCoverage rc = measure_rig_coverage(shipped_rig("humanoid_head.yaml"), poses, CoverageWorld::flat_floor(1.45),
                                              CoverageOptions{});
  ASSERT_EQ(rc.poses.size(), 4u);
  const PoseCoverage &none = pose(rc, "none"), &walk = pose(rc, "walk"), &carry = pose(rc, "carry");
  EXPECT_GT(walk.lidar_beams_on_body, 0.005);  // the two lowest beams over +-20 deg around each side
  EXPECT_GT(carry.lidar_beams_on_body, walk.lidar_beams_on_body);
  double front_box = 0;
  for (const auto& c : carry.cameras)
    if (c.name == "front") front_box = c.body_pixels;
  EXPECT_GT(front_box, 0.01);
  EXPECT_GT(carry.floor[2].lost_camera, 0.01);
  EXPECT_LT(carry.floor[2].camera, none.floor[2].camera);
  EXPECT_EQ(none.floor[2].lost_camera, 0.0);
  // Footprint: the cell under the head (the torso) and the one under the box, 0.42 m ahead.
  const int n = carry.map_cells, mid = n / 2;
  EXPECT_EQ(carry.floor_body[size_t(mid) * n + mid], 1);
  const int box_row = int(std::floor((4.0 - 0.42) / 0.1));
  EXPECT_EQ(carry.floor_body[size_t(box_row) * n + mid], 1);
  EXPECT_EQ(walk.floor_body[size_t(box_row) * n + mid], 0);
  EXPECT_EQ(none.floor_body[size_t(mid) * n + mid], 0);
}

TEST(RigCoverage, SameInputSameJsonAndImages) {
  const auto poses = select_poses(sim::EgoBodyParams{}, {"carry"});
  const Rig rig = shipped_rig("humanoid_head_4cam.yaml");
  CoverageOptions opt;
  opt.threads = 2;
  const RigCoverage a = measure_rig_coverage(rig, poses, CoverageWorld::flat_floor(1.45), opt);
  opt.threads = 1;
  const RigCoverage b = measure_rig_coverage(rig, poses, CoverageWorld::flat_floor(1.45), opt);
  EXPECT_EQ(coverage_json(a, opt).dump(), coverage_json(b, opt).dump());
  test::TempDir dir("rig_coverage_images");
  fs::create_directories(dir.dir / "a");
  fs::create_directories(dir.dir / "b");
  const auto files = write_coverage_images(a, opt, dir.dir / "a");
  EXPECT_EQ(files.size(), 5u);  // none and carry: floor + top view each; footprints
  write_coverage_images(b, opt, dir.dir / "b");
  for (const auto& f : files) EXPECT_EQ(read_file(dir.dir / "a" / f), read_file(dir.dir / "b" / f)) << f;
}

TEST(RigCoverage, BadPosesAndBodiesNameTheField) {
  try {
    select_poses(sim::EgoBodyParams{}, {"walk", "cary"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'cary'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'carry'"), std::string::npos) << e.what();
  }
  test::TempDir dir("rig_coverage_body");
  const fs::path body = dir.dir / "body.yaml";
  write_file_atomically(body, "name: b\nhead_height_m: 1.45\nshape: {torso_widht_m: 0.3}\n");
  try {
    BodySpec::load(body.string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("body.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shape.torso_widht_m"), std::string::npos) << e.what();
  }
  write_file_atomically(body, "name: b\nhead_height_m: 9\n");
  EXPECT_THROW(BodySpec::load(body.string()), InputError);
  const BodySpec shipped = BodySpec::load((fs::path(hocc::test::source_dir()) / "configs/body/humanoid.yaml").string());
  EXPECT_EQ(shipped.head_height_m, BodySpec{}.head_height_m);  // the shipped body is the default
  EXPECT_EQ(shipped.shape.shoulder_width_m, sim::EgoBodyParams{}.shoulder_width_m);
}
