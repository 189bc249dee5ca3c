// Dynamic objects keep clear of the ego humanoid (a clearance cylinder around the head) and of
// each other, on the shipped data profiles; clip seeds depend on split and index only.
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.h"
#include "data/sim/simulator.h"

using namespace hocc;
using namespace hocc::sim;

namespace {

/// Distance (xy) from point p to the box's footprint rectangle; 0 inside.
double distance_to_box(const Box& b, const Eigen::Vector2d& p) {
  const double c = std::cos(b.yaw_rad), s = std::sin(b.yaw_rad);
  const Eigen::Vector2d d = p - b.center_m.head<2>();
  const double u = std::abs(c * d.x() + s * d.y()) - b.size_m.x() / 2;
  const double v = std::abs(-s * d.x() + c * d.y()) - b.size_m.y() / 2;
  return std::hypot(std::max(u, 0.0), std::max(v, 0.0));
}

/// Checks every frame of the first `max_clips` clips of each split of a data config: no box of a
/// dynamic object reaches into the clearance cylinder around the ego origin (boxes are in the ego
/// frame, so the cylinder is the z axis).
void expect_clear(const std::string& config, int max_train, int max_val) {
  const DataConfig cfg = DataConfig::load(config_dir() / config);
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const double r = cfg.traffic.ego_clearance_m;
  int frames = 0;
  auto check_clip = [&](int index) {
    const SimClip clip(cfg, cls, index);
    for (int f = 0; f < cfg.frames_per_clip; ++f) {
      for (const Box& b : clip.boxes(f)) {
        ASSERT_GT(distance_to_box(b, {0, 0}), r)
            << config << " " << cfg.clip_name(index) << " frame " << f << ": box " << b.id << " (class " << b.class_id
            << ") enters the ego's clearance cylinder";
      }
      ++frames;
    }
  };
  for (int i = 0; i < std::min(max_train, cfg.train_clips); ++i) check_clip(i);
  for (int i = 0; i < std::min(max_val, cfg.val_clips); ++i) check_clip(cfg.train_clips + i);
  EXPECT_GT(frames, 0);
}

}  // namespace

TEST(SimTraffic, NoDynamicObjectEntersTheEgoOnTheQuickProfiles) {
  for (const char* c :
       {"data/home_quick.yaml", "data/home_smoke.yaml", "data/industrial_quick.yaml", "data/outdoor_quick.yaml"})
    expect_clear(c, 1000, 1000);
}

TEST(SimTraffic, NoDynamicObjectEntersTheEgoOnThePaperProfile) {
  // 180 + 20 clips of 200 frames: every frame (about 8 s; no rendering, boxes only).
  expect_clear("data/home_paper.yaml", 1000, 1000);
}

// With ego_body.carry_box, the box the robot holds ahead of it is kept clear too: no dynamic
// object's box reaches into its footprint, and its corners never enter static geometry.
TEST(SimTraffic, TheCarriedBoxStaysClearOfTrafficAndGeometry) {
  const DataConfig cfg = DataConfig::load(config_dir() / "data/home_body.yaml");
  ASSERT_TRUE(cfg.ego_body.enabled && cfg.ego_body.carry_box);
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const EgoBodyParams& b = cfg.ego_body;
  const Eigen::Vector2d centre(b.box_forward_m, 0);
  const double half_diagonal = 0.5 * std::hypot(b.box_size_m.x(), b.box_size_m.y());
  int frames = 0;
  for (int index : {0, 1, cfg.train_clips}) {
    const SimClip clip(cfg, cls, index);
    const FreeMap raw = FreeMap::build(clip.scene());
    for (int f = 0; f < cfg.frames_per_clip; ++f, ++frames) {
      for (const Box& o : clip.boxes(f))
        ASSERT_GT(distance_to_box(o, centre), half_diagonal)
            << cfg.clip_name(index) << " frame " << f << ": box " << o.id << " enters the carried box";
      const Transform T = clip.walk().T_scene_from_ego(f / 10.0);
      for (double dx : {-0.5, 0.5})
        for (double dy : {-0.5, 0.5}) {
          const Eigen::Vector3d corner(b.box_forward_m + dx * b.box_size_m.x(), dy * b.box_size_m.y(), 0);
          const Eigen::Vector3d p = T * corner;
          ASSERT_TRUE(raw.free({p.x(), p.y()}))
              << cfg.clip_name(index) << " frame " << f << ": the carried box enters static geometry";
        }
    }
  }
  EXPECT_GT(frames, 0);
}

TEST(SimTraffic, KeepClearMovesAPedestrianOffTheWalk) {
  // A pedestrian walking back and forth right across the walker's path must be re-timed, parked
  // or removed, and then stay out of the cylinder.
  const DataConfig cfg = DataConfig::load(config_dir() / "data/home_quick.yaml");
  const ClassSet cls = ClassSet::load(cfg.classes_path);
  const SimClip clip(cfg, cls, 0);
  Scene scene = clip.scene();
  const Walk& walk = clip.walk();
  const double T = cfg.frames_per_clip / 10.0;
  int moving = -1;
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].dynamic && !is_stationary(scene.objects[i])) moving = int(i);
  ASSERT_GE(moving, 0) << "the quick home scene has a moving object";
  // Its path: through the walker's positions at the start, middle and end of the clip.
  PathMotion& m = scene.objects[size_t(moving)].motion;
  m.points.clear();
  for (double t : {0.0, T / 2, T}) m.points.push_back(walk.T_scene_from_ego(t).translation().head<2>());
  m.start_s = 0;
  m.speed_mps = 0.01;  // nearly still at the walker's start: conflicts at every phase
  TrafficParams p;
  const TrafficReport rep = keep_clear(&scene, walk, T, p);
  EXPECT_GE(rep.rephased + rep.parked + rep.removed, 1);
  for (double t = 0; t <= T; t += 0.05) {
    const FootprintCircle c = object_footprint(scene, moving, t);
    EXPECT_GE((c.centre_m - walk.T_scene_from_ego(t).translation().head<2>()).norm(), c.radius_m + p.ego_clearance_m)
        << t;
  }
}

TEST(SimSeeds, ValidationClipsDoNotDependOnTheTrainSplitSize) {
  auto cfg_with = [](int train) {
    std::string text =
        "name: seeds\nscene_type: home\nrig: rig/humanoid_head.yaml\nclasses: classes/home.yaml\n"
        "grid: {range_m: [-10, -10, -1.5, 10, 10, 0.9], voxel_m: 0.1}\nimages: {scale: 0.1, format: png}\n"
        "seed: 7\nclips: {train: " +
        std::to_string(train) + ", val: 1, frames: 5}\n";
    return DataConfig::parse(text, "seeds");
  };
  const DataConfig small = cfg_with(2), large = cfg_with(4);
  const ClassSet cls = ClassSet::load(small.classes_path);
  const SimClip val_small(small, cls, 2), val_large(large, cls, 4), train_large(large, cls, 2);
  EXPECT_EQ(val_small.scene().description, val_large.scene().description);
  EXPECT_TRUE(val_small.T_scene_from_ego(0.4).isApprox(val_large.T_scene_from_ego(0.4), 0));
  // The large config's third train clip is not the small config's validation clip.
  EXPECT_FALSE(val_small.T_scene_from_ego(0.4).isApprox(train_large.T_scene_from_ego(0.4), 1e-6));
}
