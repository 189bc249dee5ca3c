// The robot's own body never enters the ground truth: LiDAR points labelled kEgoBodyLabel change
// neither semantics nor masks, and camera rays through self-mask pixels observe nothing.
#include <gtest/gtest.h>

#include <map>
#include <mutex>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "data/annotate/annotate.h"
#include "scene_util.h"

using namespace hocc;
using namespace hocc::annotate;
using test::SimScene;

namespace {

constexpr uint8_t kPed = 1, kWall = 6;

SimScene wall_and_walker() {
  SimScene s;
  s.ego0 = {-0.5, 0, 0};
  s.ego_velocity = {1.0, 0, 0};
  s.frames = 6;
  s.objects.push_back({{3.15, 0, -0.3}, {0, 0, 0}, {0.2, 6.9, 2.3}, kWall, 0});
  s.objects.push_back({{1.55, -2.0, -0.65}, {0, 4.0, 0}, {0.46, 0.46, 1.56}, kPed, 7});
  return s;
}

std::map<size_t, OccupancyFrame> run(const std::filesystem::path& root, ClipReport* report = nullptr) {
  const Dataset ds = Dataset::open(root);
  std::map<size_t, OccupancyFrame> frames;
  std::mutex m;
  const ClipReport r = annotate_clip(ds, "c0", AnnotateOptions{}, [&](size_t f, const OccupancyFrame& o) {
    std::lock_guard<std::mutex> lk(m);
    frames[f] = o;
  });
  if (report) *report = r;
  return frames;
}

void write_mask(const std::filesystem::path& root, int frame, const std::string& cam, const cv::Mat& m) {
  char id[16];
  std::snprintf(id, sizeof id, "%06d", frame);
  std::vector<uint8_t> buf;
  ASSERT_TRUE(cv::imencode(".png", m, buf));
  write_file_atomically(root / "c0" / id / "self_mask" / (cam + ".png"), std::string(buf.begin(), buf.end()));
}

size_t count(const std::vector<uint8_t>& v) {
  size_t n = 0;
  for (uint8_t x : v) n += x != 0;
  return n;
}

}  // namespace

TEST(EgoBody, BodyPointsNeverBecomeVoxelsNorObserveTheScene) {
  const GridSpec g = test::small_grid();
  const Rig rig = test::test_rig();
  SimScene s = wall_and_walker();
  const auto plain = test::temp_dir("body_plain"), body = test::temp_dir("body_points");
  s.write(plain, rig, g);
  // Body returns where nothing else is: around and below the sensor, and out in free space
  // (where a scene point would add a voxel and a mask_lidar ray).
  size_t added = 0;
  s.write(body, rig, g, Transform::Identity(), [&](int, LidarSweep& sw) {
    for (int k = 0; k < 200; ++k) {
      const double a = k * 0.0314;
      sw.push_back(Eigen::Vector3f(0.2f * std::cos(a), 0.25f * std::sin(a), -0.3f), 0.4f, 0, 0.0f, kEgoBodyLabel, 0);
      sw.push_back(Eigen::Vector3f(1.0f, -1.5f + 0.015f * k, -0.5f), 0.4f, 1, 0.01f, kEgoBodyLabel, 0);
      added += 2;
    }
  });
  ClipReport ra, rb;
  const auto a = run(plain, &ra);
  const auto b = run(body, &rb);
  EXPECT_EQ(rb.points_body, added);
  EXPECT_EQ(rb.points, ra.points + added);
  EXPECT_EQ(rb.points_static + rb.points_dynamic, ra.points_static + ra.points_dynamic);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [f, o] : a) {
    EXPECT_EQ(o.semantics, b.at(f).semantics) << "frame " << f;
    EXPECT_EQ(o.mask_lidar, b.at(f).mask_lidar) << "frame " << f;
    EXPECT_EQ(o.mask_camera, b.at(f).mask_camera) << "frame " << f;
    for (uint8_t v : b.at(f).semantics) ASSERT_NE(v, kEgoBodyLabel);
  }
  // The reader accepts the reserved label although it is no class of the set.
  EXPECT_NO_THROW(Dataset::open(body).read_lidar("c0", "000001"));
  std::filesystem::remove_all(plain);
  std::filesystem::remove_all(body);
}

TEST(EgoBody, CameraRaysThroughSelfMaskPixelsObserveNothing) {
  const GridSpec g = test::small_grid();
  const Rig rig = test::test_rig();
  const CameraModel& cam = rig.cameras[0].model;
  SimScene s = wall_and_walker();
  const auto root = test::temp_dir("body_masks");
  s.write(root, rig, g);
  const auto none = run(root);
  // All-zero masks: as without masks.
  for (int f = 0; f < s.frames; ++f) write_mask(root, f, "front", cv::Mat::zeros(cam.height, cam.width, CV_8UC1));
  const auto zero = run(root);
  // The bottom half is body (as a carried box would be), then all of it.
  cv::Mat half = cv::Mat::zeros(cam.height, cam.width, CV_8UC1);
  half.rowRange(cam.height / 2, cam.height).setTo(1);
  for (int f = 0; f < s.frames; ++f) write_mask(root, f, "front", half);
  const auto lower = run(root);
  for (int f = 0; f < s.frames; ++f) write_mask(root, f, "front", cv::Mat::ones(cam.height, cam.width, CV_8UC1));
  const auto all = run(root);
  for (const auto& [f, o] : none) {
    EXPECT_EQ(o.mask_camera, zero.at(f).mask_camera);
    EXPECT_EQ(o.semantics, all.at(f).semantics) << "the self-mask only changes visibility";
    EXPECT_EQ(o.mask_lidar, all.at(f).mask_lidar);
    EXPECT_EQ(count(all.at(f).mask_camera), 0u) << "frame " << f << ": the only camera sees only the body";
    const auto& m = lower.at(f).mask_camera;
    size_t extra = 0;
    for (size_t v = 0; v < m.size(); ++v) extra += m[v] && !o.mask_camera[v];
    EXPECT_EQ(extra, 0u);
    EXPECT_LT(count(m), count(o.mask_camera) * 9 / 10) << "frame " << f;
    EXPECT_GT(count(m), count(o.mask_camera) / 4) << "frame " << f;
  }
  // A mask that does not fit the camera is an InputError naming the file.
  write_mask(root, 0, "front", cv::Mat::zeros(10, 10, CV_8UC1));
  try {
    Dataset::open(root).read_self_mask("c0", "000000", "front");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("self_mask/front.png"), std::string::npos) << e.what();
  }
  // 0 / 255 (a 1-bit PNG decodes so; an 8-bit mask made for viewing) reads as 0 / 1; other values
  // are an InputError naming the file and the value.
  const CameraModel& front = rig.camera("front").model;
  cv::Mat viewable = cv::Mat::zeros(front.height, front.width, CV_8UC1);
  viewable(cv::Rect(0, 0, 5, 3)) = 255;
  write_mask(root, 0, "front", viewable);
  const cv::Mat back = Dataset::open(root).read_self_mask("c0", "000000", "front");
  EXPECT_EQ(cv::countNonZero(back == 1), 15);
  EXPECT_EQ(cv::countNonZero(back), 15);
  viewable.at<uint8_t>(2, 7) = 7;
  write_mask(root, 0, "front", viewable);
  try {
    Dataset::open(root).read_self_mask("c0", "000000", "front");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("self_mask/front.png: self-mask holds 7"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(root);
}

TEST(EgoBody, ClassSetsCannotUseTheReservedLabel) {
  const std::string base = "name: x\nfree_id: 0\nclasses:\n  - {id: 0, name: free}\n";
  EXPECT_NO_THROW(ClassSet::from_config(ConfigNode::parse(base, "c.yaml")));
  EXPECT_THROW(ClassSet::from_config(ConfigNode::parse(base + "ignore_id: 254\n", "c.yaml")), InputError);
}
