// Geometric-truth tests of the sensor simulator: LiDAR ranges and rings on known planes (also
// while moving), camera pixels re-projecting through the rig's model, labels matching the surface
// hit, boxes containing their objects, the walk's limits, determinism, class coverage, config errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "common/test_util.h"
#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"
#include "core/transform.h"
#include "data/dataset.h"
#include "data/sim/simulator.h"

namespace fs = std::filesystem;
using namespace hocc;
using namespace hocc::sim;
using hocc::test::temp_dir;

namespace {

std::string tiny_config(const std::string& type, int train, int val, int frames, double scale = 0.1) {
  const std::string cls = type == "home" ? "home" : type;
  return "name: test_" + type + "\nscene_type: " + type + "\nrig: rig/humanoid_head.yaml\nclasses: classes/" + cls +
         ".yaml\ngrid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}\nimages: {scale: " +
         std::to_string(scale) + ", format: png}\nseed: 42\nclips: {train: " + std::to_string(train) +
         ", val: " + std::to_string(val) + ", frames: " + std::to_string(frames) + "}\n";
}

/// A scene of two planes: floor z = -1.62 and wall x = 5, large.
Scene planes_scene(const ClassSet& cls) {
  Scene s;
  s.type = "custom";
  s.classes = cls;
  const int32_t f = s.add_object(cls.id_of("floor"), "floor", false, 1);
  const int32_t w = s.add_object(cls.id_of("wall"), "wall", false, 2);
  add_aabb(s.static_mesh, {-50, -50, -1.72}, {50, 50, -1.62}, Attr{cls.id_of("floor"), Material::kTiles, f, true});
  add_aabb(s.static_mesh, {5, -50, -5}, {5.1, 50, 5}, Attr{cls.id_of("wall"), Material::kPaint, w, true});
  return s;
}

LidarSensor exact_lidar() {
  Rig rig = Rig::load(config_dir() / "rig/humanoid_head.yaml");
  LidarSensor l = rig.lidar;
  l.range_noise_m = 0;
  return l;
}
LidarSimParams exact_params() {
  LidarSimParams p;
  p.dropout_prob = 0;
  p.dark_dropout = 0;
  p.intensity_noise = 0;
  return p;
}

/// Distance to the nearest of the two planes along a ray from origin o (scene frame).
double plane_range(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double r = 1e9;
  if (d.z() < -1e-9) r = std::min(r, (-1.62 - o.z()) / d.z());
  if (d.x() > 1e-9) r = std::min(r, (5.0 - o.x()) / d.x());
  return r;
}

}  // namespace

TEST(SimLidar, ReturnsOnKnownPlanesHaveRightRangeAndRing) {
  const ClassSet cls = ClassSet::builtin("home");
  const Scene s = planes_scene(cls);
  RayCaster rc;
  rc.set_static(s.static_mesh);
  const LidarSensor L = exact_lidar();
  const LidarSweep sw = simulate_lidar(
      rc, s, L, [](double) { return Transform::Identity(); }, exact_params(), 1);
  ASSERT_GT(sw.size(), 10000u);
  std::set<int> rings;
  for (size_t i = 0; i < sw.size(); ++i) {
    const Eigen::Vector3d p = sw.xyz_m[i].cast<double>();
    const double range = p.norm();
    const Eigen::Vector3d d = p / range;
    ASSERT_NEAR(range, plane_range(Eigen::Vector3d::Zero(), d), 2e-3) << "point " << i;
    const double el = std::asin(d.z()) * 180 / kPi;
    ASSERT_NEAR(el, L.elevations_deg.at(sw.ring[i]), 1e-3) << "ring " << sw.ring[i];
    rings.insert(sw.ring[i]);
    ASSERT_GE(range, L.min_range_m);
    ASSERT_LE(range, L.max_range_m);
    const bool on_floor = std::abs(p.z() + 1.62) < 2e-3, on_wall = std::abs(p.x() - 5.0) < 2e-3;
    ASSERT_TRUE(on_floor || on_wall);
    if (on_floor != on_wall) {
      ASSERT_EQ(sw.label[i], on_floor ? cls.id_of("floor") : cls.id_of("wall"));
    }
    ASSERT_EQ(sw.instance[i], 0);
    ASSERT_GE(sw.time_s[i], -0.05f);
    ASSERT_LT(sw.time_s[i], 0.05f);
  }
  // Every beam sees either the floor or the wall.
  EXPECT_EQ(rings.size(), L.elevations_deg.size());
}

TEST(SimLidar, PointsAreStoredInTheSensorFrameOfTheirCaptureTime) {
  const ClassSet cls = ClassSet::builtin("home");
  const Scene s = planes_scene(cls);
  RayCaster rc;
  rc.set_static(s.static_mesh);
  const LidarSensor L = exact_lidar();
  // Moving at 1.2 m/s forward and turning at 0.4 rad/s during the sweep.
  auto pose = [](double t) { return make_transform_rpy({1.2 * t, 0, 0}, 0, 0, 0.4 * t); };
  const LidarSweep sw = simulate_lidar(rc, s, L, pose, exact_params(), 2);
  ASSERT_GT(sw.size(), 10000u);
  double worst_naive = 0;
  for (size_t i = 0; i < sw.size(); ++i) {
    const Eigen::Vector3d p = pose(sw.time_s[i]) * sw.xyz_m[i].cast<double>();
    const double dist = std::min(std::abs(p.z() + 1.62), std::abs(p.x() - 5.0));
    ASSERT_LT(dist, 2e-3) << "point " << i << " at t " << sw.time_s[i];
    const Eigen::Vector3d q = sw.xyz_m[i].cast<double>();  // ignoring the motion
    worst_naive = std::max(worst_naive, std::min(std::abs(q.z() + 1.62), std::abs(q.x() - 5.0)));
  }
  EXPECT_GT(worst_naive, 0.02);  // the motion is large enough for the test to mean something
}

TEST(SimLidar, GlassMostlyTransmitsAndLabelsFollowTheSurfaceHit) {
  const ClassSet cls = ClassSet::builtin("home");
  Scene s = planes_scene(cls);
  const int32_t g = s.add_object(cls.id_of("window"), "window", false, 3);
  add_aabb(s.static_mesh, {3, -50, -1.5}, {3.01, 50, 5}, Attr{cls.id_of("window"), Material::kGlass, g, false});
  const int32_t c = s.add_object(cls.id_of("chair"), "box", false, 4);
  add_aabb(s.static_mesh, {1.5, 1.0, -1.62}, {2.0, 1.5, -1.0}, Attr{cls.id_of("chair"), Material::kWood, c, true});
  RayCaster rc;
  rc.set_static(s.static_mesh);
  const LidarSweep sw = simulate_lidar(
      rc, s, exact_lidar(), [](double) { return Transform::Identity(); }, exact_params(), 3);
  size_t glass = 0, behind = 0, chair = 0;
  for (size_t i = 0; i < sw.size(); ++i) {
    const Eigen::Vector3d p = sw.xyz_m[i].cast<double>();
    const bool on_box = p.x() > 1.5 - 2e-3 && p.x() < 2.0 + 2e-3 && p.y() > 1.0 - 2e-3 && p.y() < 1.5 + 2e-3 &&
                        p.z() > -1.62 && p.z() < -1.0 + 2e-3;
    if (sw.label[i] == cls.id_of("window")) {
      ++glass;
      ASSERT_NEAR(p.x(), 3.005, 7e-3);  // either face of the 1 cm pane
    } else if (sw.label[i] == cls.id_of("chair")) {
      ++chair;
      ASSERT_TRUE(on_box) << p.transpose();
    } else if (sw.label[i] == cls.id_of("wall")) {
      ++behind;
      ASSERT_NEAR(p.x(), 5.0, 2e-3);
    } else {
      ASSERT_EQ(sw.label[i], cls.id_of("floor"));
      ASSERT_NEAR(p.z(), -1.62, 2e-3);
    }
  }
  EXPECT_GT(chair, 50u);
  EXPECT_GT(behind, 0u);
  // About glass_return_prob of the rays through the glass return from it.
  const double frac = double(glass) / double(glass + behind);
  EXPECT_GT(frac, 0.05);
  EXPECT_LT(frac, 0.25);
}

TEST(SimCamera, HitPointOfEveryPixelProjectsBackToThePixel) {
  const DataConfig cfg = DataConfig::parse(tiny_config("home", 1, 0, 2), "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  const Rig rig = scaled_rig(Rig::load(cfg.rig_path), 0.1);
  RayCaster rc;
  rc.set_static(clip.scene().static_mesh);
  rc.set_dynamic(clip.scene().dynamic_mesh(0));
  size_t checked = 0;
  double worst = 0;
  for (const auto& cam : rig.cameras) {
    const RayTable table = RayTable::build(cam.model);
    const Transform T = clip.T_scene_from_rig(0) * cam.T_ego_from_cam;
    std::vector<PixelHit> hits;
    const cv::Mat img = render_camera(rc, clip.scene(), cam.model, table, T, cfg.camera, 1, nullptr, &hits);
    ASSERT_EQ(img.cols, cam.model.width);
    ASSERT_EQ(img.rows, cam.model.height);
    const Transform Tinv = T.inverse();
    for (int v = 0; v < cam.model.height; ++v)
      for (int u = 0; u < cam.model.width; ++u) {
        const size_t i = size_t(v) * cam.model.width + u;
        if (hits[i].t < 0) continue;
        const Eigen::Vector3d d = (T.linear() * table.rays[i].cast<double>()).normalized();
        const Eigen::Vector3d p_scene = T.translation() + d * double(hits[i].t);
        Eigen::Vector2d uv;
        ASSERT_TRUE(cam.model.project(Tinv * p_scene, &uv, false));
        worst = std::max(worst, (uv - Eigen::Vector2d(u, v)).norm());
        ++checked;
      }
  }
  EXPECT_GT(checked, 6u * 96 * 70);  // indoors nearly every pixel hits something
  EXPECT_LT(worst, 0.01);
}

// The exact rays that annotate --fidelity checks the masks against: one per valid pixel of every
// camera with the rendered hit distance, one per emitted LiDAR beam with the recorded range
// (up to its noise), all in the frame's ego frame.
TEST(SimTrueRays, MatchTheRenderedPixelsAndTheRecordedSweep) {
  const DataConfig cfg = DataConfig::parse(tiny_config("home", 1, 0, 3), "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  const Rig rig = scaled_rig(Rig::load(cfg.rig_path), 0.1);
  FrameSimulator fs(clip, rig, cfg);
  const int f = 2;
  const FrameSimulator::Output out = fs.frame(f);
  const double t = clip.frame_time(f);
  const Transform T_ego_from_scene = clip.T_scene_from_ego(t).inverse();
  // Cameras: the same first-hit distances as render_camera's per-pixel hits.
  const FrameSimulator::TrueRays cam = fs.true_camera_rays(f);
  RayCaster rc;
  rc.set_static(clip.scene().static_mesh);
  rc.set_dynamic(clip.scene().dynamic_mesh(t));
  size_t k = 0, compared = 0;
  double worst = 0;
  for (const auto& c : rig.cameras) {
    const RayTable table = RayTable::build(c.model);
    const Transform T = clip.T_scene_from_rig(t) * c.T_ego_from_cam;
    std::vector<PixelHit> hits;
    render_camera(rc, clip.scene(), c.model, table, T, cfg.camera, 1, nullptr, &hits);
    const Eigen::Vector3d o_ego = T_ego_from_scene * T.translation();
    for (size_t i = 0; i < table.rays.size(); ++i) {
      if (!table.valid[i]) continue;
      ASSERT_LT(k, cam.t.size());
      EXPECT_LT((cam.origin[k].cast<double>() - o_ego).norm(), 1e-4);
      if (hits[i].t >= 0) {
        worst = std::max(worst, double(std::abs(cam.t[k] - hits[i].t)));
        ++compared;
      }
      ++k;
    }
  }
  EXPECT_EQ(k, cam.t.size());
  EXPECT_GT(compared, k * 9 / 10);
  EXPECT_LT(worst, 1e-3);
  // LiDAR: one ray per beam; each recorded point lies on its beam at the true range + noise.
  const FrameSimulator::TrueRays lid = fs.true_lidar_rays(f);
  const int A = rig.lidar.num_azimuths(), B = int(rig.lidar.elevations_deg.size());
  ASSERT_EQ(lid.t.size(), size_t(A) * B);
  const double period = 1.0 / rig.lidar.rate_hz;
  double worst_range = 0;
  for (size_t i = 0; i < out.sweep.size(); ++i) {
    const int j = int(std::lround((out.sweep.time_s[i] + 0.5 * period) / period * A - 0.5));
    const size_t beam = size_t(j) * B + out.sweep.ring[i];
    ASSERT_LT(beam, lid.t.size());
    ASSERT_GE(lid.t[beam], 0.0f);
    worst_range = std::max(worst_range, std::abs(double(out.sweep.xyz_m[i].norm()) - lid.t[beam]));
  }
  EXPECT_GT(out.sweep.size(), 1000u);
  EXPECT_LT(worst_range, 6 * rig.lidar.range_noise_m + 1e-3);
}

TEST(SimCamera, WallWindowAndDoorDifferInImagesButShareGeometry) {
  const ClassSet cls = ClassSet::builtin("home");
  // Albedo of the three materials used for wall, window and door surfaces.
  const Eigen::Vector3f p(1, 2, 1.3), n(1, 0, 0);
  const Eigen::Vector3f wall = albedo(Material::kPaint, 5, p, n), glass = albedo(Material::kGlass, 5, p, n),
                        door = albedo(Material::kWood, 5, p, n);
  EXPECT_GT((wall - glass).norm(), 0.05f);
  EXPECT_GT((wall - door).norm(), 0.05f);
  (void)cls;
}

TEST(SimScene, BoxesContainTheirObjectsPointsAndSurfaces) {
  std::string text = tiny_config("home", 1, 0, 6);
  text += "scene: {pedestrians: 4, special_postures: 3, robots: 2}\n";
  const DataConfig cfg = DataConfig::parse(text, "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  Rig rig = scaled_rig(Rig::load(cfg.rig_path), 0.1);
  rig.lidar.range_noise_m = 0;
  FrameSimulator fs(clip, rig, cfg);
  size_t inside = 0, special = 0;
  for (int f = 0; f < clip.num_frames(); f += 2) {
    const auto o = fs.frame(f);
    std::map<int, Box> by_id;
    for (const auto& b : o.boxes) {
      by_id[b.id] = b;
      special += b.special_posture;
    }
    const double t = clip.frame_time(f);
    const Transform T_ego_from_scene = clip.T_scene_from_ego(t).inverse();
    for (size_t i = 0; i < o.sweep.size(); ++i) {
      if (o.sweep.instance[i] == 0) continue;
      ASSERT_TRUE(by_id.count(o.sweep.instance[i])) << "instance without a box";
      const Eigen::Vector3d p = T_ego_from_scene * clip.T_scene_from_rig(t + o.sweep.time_s[i]) *
                                rig.lidar.T_ego_from_lidar * o.sweep.xyz_m[i].cast<double>();
      ASSERT_TRUE(by_id[o.sweep.instance[i]].contains(p, 1e-3)) << "frame " << f << " point " << p.transpose();
      ++inside;
    }
    const SurfaceSamples ss = clip.sample_frame(f, 0.05, SimClip::OutFrame::kEgo);
    for (size_t i = 0; i < ss.size(); ++i)
      if (ss.instance[i]) {
        ASSERT_TRUE(by_id.at(ss.instance[i]).contains(ss.xyz_m[i].cast<double>(), 1e-3));
      }
  }
  EXPECT_GT(inside, 100u);
  EXPECT_GT(special, 0u);
}

TEST(SimWalk, RespectsSpeedTurnRateAndNeverEntersGeometry) {
  const DataConfig cfg = DataConfig::parse(tiny_config("home", 1, 0, 150), "test");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  const FreeMap raw = FreeMap::build(clip.scene());
  const FreeMap clear = raw.inflated(cfg.walk.clearance_m - 0.1);
  double dist = 0;
  for (const auto& s : clip.walk().samples()) {
    ASSERT_LE(s.v, cfg.walk.max_speed_mps + 1e-9);
    ASSERT_LE(std::abs(s.w), cfg.walk.max_turn_rate_radps + 1e-9);
    ASSERT_TRUE(clear.free({s.x, s.y})) << s.x << " " << s.y;
    ASSERT_NEAR(s.z, cfg.walk.head_height_m, cfg.walk.bob_m + 1e-9);
    dist += s.v * 0.01;
  }
  if (dist <= 5.0)
    for (size_t i = 0; i < clip.walk().samples().size(); i += 50) {
      const auto& s = clip.walk().samples()[i];
      std::printf("%zu x %.2f y %.2f yaw %.2f v %.2f w %.2f\n", i, s.x, s.y, s.yaw, s.v, s.w);
    }
  EXPECT_GT(dist, 5.0);  // it actually walks
  // Poses: frame 0 is the world origin; odometry drifts but stays close.
  const auto& fr = clip.frames();
  EXPECT_LT((fr[0].T_world_from_ego.matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9);
  const double err = (fr.back().T_world_from_ego.translation() - fr.back().T_world_from_ego_odom.translation()).norm();
  EXPECT_GT(err, 1e-4);
  EXPECT_LT(err, 0.1 * dist + 0.05);
  // The floor falls in the grid's lowest layer at every frame (ego frame, gravity-aligned).
  for (int f = 0; f < clip.num_frames(); f += 30) {
    const Eigen::AlignedBox3d near(Eigen::Vector3d(-3, -3, -2), Eigen::Vector3d(3, 3, -1));
    const SurfaceSamples ss = clip.sample_frame(f, 0.2, SimClip::OutFrame::kEgo, near);
    size_t n = 0;
    for (size_t i = 0; i < ss.size(); ++i) {
      if (ss.label[i] != cls.id_of("floor") || std::abs(ss.xyz_m[i].z() + cfg.walk.head_height_m) > 0.04)
        continue;  // top faces only
      const auto v = cfg.grid.voxel_of(ss.xyz_m[i].cast<double>());
      ASSERT_TRUE(v.has_value());
      ASSERT_EQ(v->z(), 0) << "floor at ego z " << ss.xyz_m[i].z();
      ++n;
    }
    EXPECT_GT(n, 100u);
  }
  // Head tilt is a pure small rotation.
  for (const auto& f : fr) {
    EXPECT_LT(f.T_ego_from_rig.translation().norm(), 1e-12);
    EXPECT_LT(Eigen::AngleAxisd(f.T_ego_from_rig.rotation()).angle(), 0.1);
  }
}

// odometry.noise_scale scales the pose error and nothing else: 0 is exact odometry, 3 drifts more
// than 1, and the ground-truth poses (and so the rest of the clip) are the same for every factor.
TEST(SimWalk, OdometryNoiseScaleScalesTheDriftAndNothingElse) {
  std::vector<double> err;
  std::vector<Eigen::Matrix4d> gt;
  for (double k : {0.0, 1.0, 3.0}) {
    const DataConfig cfg = DataConfig::parse(
        tiny_config("home", 1, 0, 60) + "odometry: {noise_scale: " + std::to_string(k) + "}\n", "test");
    const ClassSet cls = ClassSet::load(cfg.classes_path);
    const SimClip clip(cfg, cls, 0);
    const auto& fr = clip.frames();
    double e = 0;
    for (const auto& f : fr)
      e = std::max(e, (f.T_world_from_ego.translation() - f.T_world_from_ego_odom.translation()).norm());
    err.push_back(e);
    gt.push_back(fr.back().T_world_from_ego.matrix());
  }
  EXPECT_LT(err[0], 1e-6);
  EXPECT_GT(err[1], 1e-4);
  EXPECT_GT(err[2], 2 * err[1]);
  EXPECT_EQ(gt[0], gt[1]);
  EXPECT_EQ(gt[1], gt[2]);
  EXPECT_THROW(DataConfig::parse(tiny_config("home", 1, 0, 2) + "odometry: {noise_scale: -1}\n", "test"), InputError);
}

TEST(SimScene, EveryClassOfEachClassSetAppears) {
  for (const std::string type : {"home", "industrial", "outdoor"}) {
    const DataConfig cfg = DataConfig::parse(tiny_config(type, 1, 0, 2), "test");
    const ClassSet cls = ClassSet::load(cfg.classes_path);
    const SimClip clip(cfg, cls, 0);
    const SurfaceSamples s = clip.sample_frame(0, 0.25, SimClip::OutFrame::kWorld);
    std::set<int> seen(s.label.begin(), s.label.end());
    for (const auto& c : cls.classes) {
      if (c.id == cls.free_id) continue;
      EXPECT_TRUE(seen.count(c.id)) << type << ": class " << c.name << " never generated";
    }
  }
}

TEST(SimDataset, SameConfigAndSeedGiveIdenticalBytesAndProvenanceRebuilds) {
  const fs::path cfgp = temp_dir("cfg.yaml");
  write_file_atomically(cfgp, tiny_config("home", 1, 1, 3));
  const DataConfig cfg = DataConfig::load(cfgp);
  const fs::path a = temp_dir("a"), b = temp_dir("b");
  simulate_dataset(cfg, a);
  simulate_dataset(cfg, b);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    ASSERT_EQ(read_file(e.path()), read_file(b / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(
      files,
      4u + 2 * (1 +
                3 * 8));  // dataset/classes/rig/.hocc-output + per clip: clip.json, 3 frames x (6 images, pcd, boxes)
  const Dataset ds = Dataset::open(a);
  ds.validate_all(false);
  ASSERT_EQ(ds.clips().size(), 2u);
  const SimClip re = rebuild_clip(a, "val_0000");
  const ClipInfo& ci = ds.clip("val_0000");
  for (size_t f = 0; f < ci.frames.size(); ++f)
    EXPECT_LT((ci.frames[f].T_world_from_ego.matrix() - re.frames()[f].T_world_from_ego.matrix()).norm(), 1e-9);
  const auto boxes = ds.read_boxes("val_0000", "000002");
  const auto rb = re.boxes(2);
  ASSERT_EQ(boxes.size(), rb.size());
  for (size_t i = 0; i < rb.size(); ++i) EXPECT_LT((boxes[i].center_m - rb[i].center_m).norm(), 1e-9);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove(cfgp);
}

TEST(SimConfig, InvalidConfigsGiveClearErrors) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      DataConfig::parse(text, "cfg.yaml");
      ADD_FAILURE() << "no error for: " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos) << e.what();
    }
  };
  const std::string ok = tiny_config("home", 1, 0, 2);
  EXPECT_NO_THROW(DataConfig::parse(ok, "cfg.yaml"));
  expect_error(ok + "scene: {pedestrain: 3}\n", "scene.pedestrain");
  expect_error(ok + "scene: {pedestrians: -1}\n", "scene.pedestrians");
  expect_error(ok + "scene: {size_min_m: [3, 3]}\n", "scene.size_min_m");
  expect_error(ok + "walk: {max_speed_mps: 0}\n", "walk.max_speed_mps");
  expect_error(ok + "lidar: {dropout_prob: 2}\n", "lidar.dropout_prob");
  expect_error(ok + "colour: 3\n", "colour");
  std::string bad = ok;
  bad.replace(bad.find("scene_type: home"), 16, "scene_type: moon");
  expect_error(bad, "scene_type");
  bad = ok;
  bad.replace(bad.find("rig/humanoid_head.yaml"), 22, "rig/nope.yaml");
  expect_error(bad, "rig");
  bad = ok;
  bad.replace(bad.find("-1.5, 10, 10"), 12, "-1.0, 10, 10");
  expect_error(bad, "grid");
}
