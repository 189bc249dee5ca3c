// The robot's own body in the simulated sensors: where the LiDAR and the cameras see it, that it
// is posed at each LiDAR column's capture time and swings its arms with the gait, that with
// ego_body off nothing changes, and that its config errors name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "data/dataset.h"
#include "data/sim/ego_body.h"
#include "data/sim/simulator.h"

namespace fs = std::filesystem;
using namespace hocc;
using namespace hocc::sim;
using hocc::test::temp_dir;

namespace {

std::string config(int frames, const std::string& extra = "", double scale = 0.1) {
  return "name: test_body\nscene_type: home\nrig: rig/humanoid_head.yaml\nclasses: classes/home.yaml\n"
         "grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}\nimages: {scale: " +
         std::to_string(scale) +
         ", format: png}\nseed: 42\nclips: {train: 1, val: 0, frames: " + std::to_string(frames) + "}\n" + extra;
}

/// Floor at z = -1.45 below the ego origin (the head height) and a wall 5 m ahead.
Scene floor_scene(const ClassSet& cls) {
  Scene s;
  s.type = "custom";
  s.classes = cls;
  const int32_t f = s.add_object(cls.id_of("floor"), "floor", false, 1);
  const int32_t w = s.add_object(cls.id_of("wall"), "wall", false, 2);
  add_aabb(s.static_mesh, {-50, -50, -1.55}, {50, 50, -1.45}, Attr{cls.id_of("floor"), Material::kTiles, f, true});
  add_aabb(s.static_mesh, {5, -50, -5}, {5.1, 50, 5}, Attr{cls.id_of("wall"), Material::kPaint, w, true});
  return s;
}

LidarSimParams exact_params() {
  LidarSimParams p;
  p.dropout_prob = 0;
  p.dark_dropout = 0;
  p.intensity_noise = 0;
  return p;
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  // Closest point by projection onto the plane, falling back to the edges outside the triangle.
  const Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.squaredNorm() < 1e-20) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d q = p - n.dot(p - a) / n.squaredNorm() * n;
  const bool inside =
      (b - a).cross(q - a).dot(n) >= 0 && (c - b).cross(q - b).dot(n) >= 0 && (a - c).cross(q - c).dot(n) >= 0;
  if (inside) return (p - q).norm();
  auto seg = [&](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    const double s = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
    return (p - (u + s * (v - u))).norm();
  };
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}

double distance_to_mesh(const Mesh& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles)
    best = std::min(best, point_triangle_distance(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                                                  m.vertices[t[2]].cast<double>()));
  return best;
}

EgoBodyParams body_on(bool carry = false) {
  EgoBodyParams p;
  p.enabled = true;
  p.carry_box = carry;
  return p;
}

}  // namespace

TEST(EgoBody, ConfigIsOffByDefaultAndErrorsNameTheKey) {
  EXPECT_FALSE(DataConfig::parse(config(2), "cfg.yaml").ego_body.enabled);
  const DataConfig on = DataConfig::parse(
      config(2, "ego_body: {enabled: true, carry_box: true, box_size_m: [0.3, 0.5, 0.2]}\n"), "cfg.yaml");
  EXPECT_TRUE(on.ego_body.enabled && on.ego_body.carry_box);
  EXPECT_DOUBLE_EQ(on.ego_body.box_size_m.y(), 0.5);
  auto expect_error = [](const std::string& extra, const std::string& needle) {
    try {
      DataConfig::parse(config(2, extra), "cfg.yaml");
      ADD_FAILURE() << "no error for: " << extra;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos) << e.what();
    }
  };
  expect_error("ego_body: {enabled: true, shoulder_widht_m: 0.5}\n", "ego_body.shoulder_widht_m");
  expect_error("ego_body: {arm_swing_deg: 90}\n", "ego_body.arm_swing_deg");
  expect_error("ego_body: {shoulder_drop_m: 0.0}\n", "ego_body.shoulder_drop_m");
  expect_error("ego_body: {box_size_m: [0.3, 0.4]}\n", "ego_body.box_size_m");
  expect_error("ego_body: {enabled: maybe}\n", "ego_body.enabled");
  expect_error("ego_body: {carry_box: true, box_drop_m: 0.15}\n", "ego_body.box_drop_m");
}

TEST(EgoBody, DownwardBeamsHitTheShouldersAndBodyPointsAreLabelled) {
  const ClassSet cls = ClassSet::builtin("home");
  const Scene s = floor_scene(cls);
  Rig rig = Rig::load(config_dir() / "rig/humanoid_head.yaml");
  rig.lidar.range_noise_m = 0;
  const EgoBodyParams P = body_on();
  const Mesh body = ego_body_mesh(P, 0.0);
  RayCaster rc;
  rc.set_static(s.static_mesh);
  auto pose = [&](double) { return rig.lidar.T_ego_from_lidar; };  // ego at the scene origin
  const LidarSweep off = simulate_lidar(rc, s, rig.lidar, pose, exact_params(), 7);
  for (uint8_t l : off.label) ASSERT_NE(l, kEgoBodyLabel);
  rc.set_body({body}, 0, 0);
  const LidarSweep on = simulate_lidar(rc, s, rig.lidar, pose, exact_params(), 7);
  size_t body_points = 0, yoke_top = 0;
  for (size_t i = 0; i < on.size(); ++i) {
    const Eigen::Vector3d p = rig.lidar.T_ego_from_lidar * on.xyz_m[i].cast<double>();
    const double d = distance_to_mesh(body, p);
    if (on.label[i] != kEgoBodyLabel) {
      EXPECT_GT(d, 0.01) << "a scene point on the body";
      continue;
    }
    ++body_points;
    EXPECT_EQ(on.instance[i], 0);
    EXPECT_LT(d, 1e-3);
    EXPECT_LE(rig.lidar.elevations_deg[on.ring[i]], -45.0) << "only the downward beams reach the body";
    yoke_top += std::abs(p.z() + P.shoulder_drop_m) < 1e-3 && std::abs(p.y()) > 0.15;
  }
  EXPECT_GT(body_points, 300u);
  EXPECT_GT(yoke_top, body_points / 2) << "most body returns are on the shoulders";
  // Those beams reach the floor without the body.
  EXPECT_GT(off.size(), on.size() - body_points);
}

TEST(EgoBody, LidarSeesTheBodyWhereItIsAtEachColumnsCaptureTime) {
  DataConfig cfg = DataConfig::parse(config(30, "ego_body: {enabled: true, arm_swing_deg: 30}\n"), "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  Rig rig = scaled_rig(Rig::load(cfg.rig_path), 0.1);
  rig.lidar.range_noise_m = 0;
  FrameSimulator sim(clip, rig, cfg);
  // The fastest frame: a body posed at the frame time would be off by up to half a sweep of motion.
  int f = 0;
  for (int k = 0; k < clip.num_frames(); ++k)
    if (clip.walk().speed(clip.frame_time(k)) > clip.walk().speed(clip.frame_time(f))) f = k;
  ASSERT_GT(clip.walk().speed(clip.frame_time(f)), 0.4);
  const FrameSimulator::Output out = sim.frame(f);
  size_t body_points = 0;
  double worst = 0;
  for (size_t i = 0; i < out.sweep.size(); ++i) {
    if (out.sweep.label[i] != kEgoBodyLabel) continue;
    const double t = clip.frame_time(f) + out.sweep.time_s[i];
    const Eigen::Vector3d p_ego =
        clip.walk().T_ego_from_rig(t) * rig.lidar.T_ego_from_lidar * out.sweep.xyz_m[i].cast<double>();
    worst = std::max(worst, distance_to_mesh(ego_body_mesh(cfg.ego_body, clip.walk().arm_swing(t)), p_ego));
    ++body_points;
  }
  EXPECT_GT(body_points, 300u);
  EXPECT_LT(worst, 2e-3);
  // The exact rays of annotate --fidelity leave the body's beams and pixels out.
  const FrameSimulator::TrueRays lid = sim.true_lidar_rays(f);
  EXPECT_LT(lid.t.size(), size_t(rig.lidar.num_azimuths()) * rig.lidar.elevations_deg.size());
}

TEST(EgoBody, ArmsSwingWithTheGait) {
  const EgoBodyParams P = body_on();
  // Lowest vertex of each arm (the elbow's rim): forward for +1 on the left, back on the right.
  auto elbow_x = [&](double swing, int side) {
    const Mesh m = ego_body_mesh(P, swing);
    double zmin = 1e9, x = 0;
    for (const auto& v : m.vertices)
      if (side * v.y() > 0.5 * P.torso_width_m + 1e-3 && v.z() < zmin) {  // beside the torso
        zmin = v.z();
        x = v.x();
      }
    return x;
  };
  const double reach = P.arm_length_m * std::sin(P.arm_swing_deg * M_PI / 180);
  EXPECT_NEAR(elbow_x(1, +1), reach, 0.06);
  EXPECT_NEAR(elbow_x(1, -1), -reach, 0.06);
  EXPECT_NEAR(elbow_x(-1, +1), -reach, 0.06);
  EXPECT_NEAR(elbow_x(0, +1), 0.0, P.arm_radius_m + 1e-6);
  EXPECT_EQ(ego_body_mesh(P, 1).triangles.size(), ego_body_mesh(P, -1).triangles.size());
  // The walk's swing alternates once per stride (two steps) and is 0 standing.
  const DataConfig cfg = DataConfig::parse(config(40), "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  int sign_changes = 0;
  double peak = 0, prev = 0;
  for (double t = 0; t < 4.0; t += 0.01) {
    const double s = clip.walk().arm_swing(t);
    EXPECT_LE(std::abs(s), 1.0 + 1e-9);
    if (clip.walk().speed(t) < 1e-6) {
      EXPECT_NEAR(s, 0.0, 0.05);
    }
    if (prev * s < 0) ++sign_changes;
    peak = std::max(peak, std::abs(s));
    if (s != 0) prev = s;
  }
  EXPECT_GT(peak, 0.4);
  EXPECT_GE(sign_changes, 3);
  EXPECT_LE(sign_changes, int(4.0 * cfg.walk.step_hz) + 1);
}

// Reaching forward over a table: both forearms level and ahead, ending reach_hands_forward_m in
// front of the head, whatever the gait's swing; not together with a carried box.
TEST(EgoBody, ReachHoldsBothArmsForward) {
  EgoBodyParams P = body_on();
  P.reach = true;
  for (double swing : {-1.0, 0.0, 1.0}) {
    const Mesh m = ego_body_mesh(P, swing);
    double front_left = -1e9, front_right = -1e9;
    for (const auto& v : m.vertices) {
      if (v.y() > 0.1) front_left = std::max(front_left, double(v.x()));
      if (v.y() < -0.1) front_right = std::max(front_right, double(v.x()));
    }
    EXPECT_NEAR(front_left, reach_hands_forward_m(P), 0.05) << swing;
    EXPECT_NEAR(front_right, front_left, 1e-5) << swing;
  }
  EXPECT_GT(reach_hands_forward_m(P), 0.5);
  try {
    DataConfig::parse(config(2, "ego_body: {enabled: true, carry_box: true, reach: true}\n"), "cfg.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ego_body.reach"), std::string::npos) << e.what();
  }
}

TEST(EgoBody, SelfMasksAtTheBottomOfTheCamerasAndTheBoxInFront) {
  const ClassSet cls = ClassSet::builtin("home");
  const Scene s = floor_scene(cls);
  const Rig rig = scaled_rig(Rig::load(config_dir() / "rig/humanoid_head.yaml"), 0.25);
  for (bool carry : {false, true}) {
    RayCaster rc;
    rc.set_static(s.static_mesh);
    rc.set_body({ego_body_mesh(body_on(carry), 0.0)}, 0, 0);
    std::map<std::string, size_t> count;
    for (const auto& cam : rig.cameras) {
      const RayTable table = RayTable::build(cam.model);
      std::vector<PixelHit> hits;
      cv::Mat mask;
      render_camera(rc, s, cam.model, table, cam.T_ego_from_cam, CameraSimParams{}, 1, nullptr, &hits, &mask);
      ASSERT_EQ(mask.type(), CV_8UC1);
      ASSERT_EQ(mask.cols, cam.model.width);
      size_t& n = count[cam.name];
      for (int v = 0; v < mask.rows; ++v)
        for (int u = 0; u < mask.cols; ++u) {
          const uint8_t m = mask.at<uint8_t>(v, u);
          ASSERT_LE(m, 1);
          ASSERT_EQ(m == 1, hits[size_t(v) * mask.cols + u].class_id == kEgoBodyLabel)
              << cam.name << " " << u << "," << v;
          if (!m) continue;
          ++n;
          EXPECT_GT(v, mask.rows / 2) << cam.name << ": the body is below the head";
        }
    }
    for (const char* side : {"front_left", "front_right", "back_left", "back_right"})
      EXPECT_GT(count[side], 0u) << side << (carry ? " carrying" : "");
    if (carry) {
      EXPECT_GT(count["front"], 200u) << "the carried box fills the bottom of the front image";
    }
  }
}

TEST(EgoBody, OffLeavesTheDatasetUnchangedAndOnWritesSelfMasks) {
  const DataConfig plain = DataConfig::parse(config(2), "test");
  const DataConfig off = DataConfig::parse(config(2, "ego_body: {enabled: false, carry_box: true}\n"), "test");
  const DataConfig on = DataConfig::parse(config(2, "ego_body: {enabled: true, carry_box: true}\n"), "test");
  const fs::path a = temp_dir("plain"), b = temp_dir("off"), c = temp_dir("on");
  simulate_dataset(plain, a);
  simulate_dataset(off, b);
  simulate_dataset(on, c);
  size_t files = 0, differ = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file() || e.path().filename() == "dataset.yaml") continue;  // provenance holds the config text
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_EQ(read_file(e.path()), read_file(b / rel)) << rel;
    differ += read_file(e.path()) != read_file(c / rel);
    ++files;
  }
  EXPECT_EQ(files, 2u + 1 + 2 * 8 + 1);  // + the .hocc-output marker
  EXPECT_FALSE(fs::exists(a / "train_0000" / "000000" / "self_mask"));
  EXPECT_GT(differ, 2u);  // the sweeps and the images that see the body
  const Dataset ds = Dataset::open(c);
  ds.validate_all(false);
  size_t body_pixels = 0;
  for (const auto& cam : ds.rig().cameras) {
    const cv::Mat m = ds.read_self_mask("train_0000", "000001", cam.name);
    ASSERT_FALSE(m.empty()) << cam.name;
    body_pixels += size_t(cv::countNonZero(m));
  }
  EXPECT_GT(body_pixels, 0u);
  EXPECT_TRUE(ds.read_self_mask("train_0000", "000001", "front").rows > 0);
  EXPECT_TRUE(Dataset::open(a).read_self_mask("train_0000", "000001", "front").empty());
  size_t body_points = 0;
  for (uint8_t l : ds.read_lidar("train_0000", "000001").label) body_points += l == kEgoBodyLabel;
  EXPECT_GT(body_points, 100u);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}
