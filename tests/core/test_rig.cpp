#include <gtest/gtest.h>

#include "core/classset.h"
#include "core/config.h"
#include "core/grid.h"
#include "core/rig.h"
#include "common/paths.h"

using namespace hocc;

namespace {
std::string rig_path(const std::string& n) { return hocc::test::source_dir() + "/configs/rig/" + n + ".yaml"; }
std::string expect_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}
}  // namespace

TEST(Rig, HumanoidHeadMatchesTheReport) {
  for (const char* name : {"humanoid_head", "humanoid_head_rational"}) {
    const Rig rig = Rig::load(rig_path(name));
    ASSERT_EQ(rig.cameras.size(), 6u);
    for (const auto& c : rig.cameras) {
      EXPECT_EQ(c.model.width, 960);
      EXPECT_EQ(c.model.height, 768);
      EXPECT_NEAR(c.model.fov_deg().x(), 118, 1e-6) << c.name;
      EXPECT_NEAR(c.model.fov_deg().y(), 92, 1e-6) << c.name;
    }
    EXPECT_EQ(rig.lidar.elevations_deg.size(), 40u);
    EXPECT_NEAR(rig.lidar.elevations_deg.back() - rig.lidar.elevations_deg.front(), 59.0, 1e-9);
    EXPECT_EQ(rig.lidar.num_azimuths(), 1800);
    // the front camera's optical axis points along ego +x, the back camera's along -x
    const Eigen::Vector3d zf = rig.camera("front").T_ego_from_cam.linear().col(2);
    const Eigen::Vector3d zb = rig.camera("back").T_ego_from_cam.linear().col(2);
    EXPECT_NEAR(zf.x(), 1.0, 1e-12);
    EXPECT_NEAR(zb.x(), -1.0, 1e-12);
    // image "down" is ego -z
    EXPECT_NEAR(rig.camera("front").T_ego_from_cam.linear().col(1).z(), -1.0, 1e-12);
  }
}

TEST(Rig, SixCamerasCoverTheFullCircle) {
  const Rig rig = Rig::load(rig_path("humanoid_head"));
  for (int a = 0; a < 360; ++a) {
    const double t = a * M_PI / 180;
    const Eigen::Vector3d p_ego(5 * std::cos(t), 5 * std::sin(t), 0);
    int seen = 0;
    for (const auto& c : rig.cameras) {
      Eigen::Vector2d uv;
      if (c.model.project(c.T_ego_from_cam.inverse() * p_ego, &uv)) ++seen;
    }
    EXPECT_GE(seen, 1) << "azimuth " << a;
  }
}

TEST(Rig, RoundTripThroughYaml) {
  const Rig rig = Rig::load(rig_path("humanoid_head_rational"));
  const Rig back = Rig::from_config(ConfigNode::parse(rig.to_yaml(), "written"));
  ASSERT_EQ(back.cameras.size(), rig.cameras.size());
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    EXPECT_NEAR(back.cameras[i].model.fx, rig.cameras[i].model.fx, 1e-9);
    EXPECT_EQ(back.cameras[i].model.dist, rig.cameras[i].model.dist);
    EXPECT_LT((back.cameras[i].T_ego_from_cam.matrix() - rig.cameras[i].T_ego_from_cam.matrix()).norm(), 1e-12);
  }
  EXPECT_EQ(back.lidar.elevations_deg, rig.lidar.elevations_deg);
}

TEST(Rig, ErrorsNameFileAndKey) {
  const std::string base = R"(name: r
cameras:
  - name: c
    model: pinhole
    width: 64
    height: 48
    fx: 50
    fy: 50
    T_ego_from_cam: {translation_m: [0, 0, 0], rpy_deg: [0, 0, 0]}
lidar:
  beams_deg: {min: -10, max: 10, count: 4}
  T_ego_from_lidar: {translation_m: [0, 0, 0]}
)";
  EXPECT_NO_THROW(Rig::from_config(ConfigNode::parse(base, "rig.yaml")));
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = base;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  std::string e = expect_error([&] { Rig::from_config(ConfigNode::parse(with("fx: 50", "fx: .nan"), "rig.yaml")); });
  EXPECT_NE(e.find("rig.yaml: cameras[0]"), std::string::npos) << e;
  e = expect_error([&] { Rig::from_config(ConfigNode::parse(with("fy: 50", "fy: 50\n    fz: 3"), "rig.yaml")); });
  EXPECT_NE(e.find("cameras[0].fz: unknown key"), std::string::npos) << e;
  e = expect_error([&] { Rig::from_config(ConfigNode::parse(with("width: 64", "width: wide"), "rig.yaml")); });
  EXPECT_NE(e.find("cameras[0].width"), std::string::npos) << e;
  e = expect_error([&] { Rig::from_config(ConfigNode::parse(with("count: 4", "count: 0"), "rig.yaml")); });
  EXPECT_NE(e.find("lidar.beams_deg"), std::string::npos) << e;
  e = expect_error(
      [&] { Rig::from_config(ConfigNode::parse(with("rpy_deg: [0, 0, 0]", "rpy_deg: [0, 0]"), "rig.yaml")); });
  EXPECT_NE(e.find("T_ego_from_cam.rpy_deg"), std::string::npos) << e;
  e = expect_error([&] { Rig::from_config(ConfigNode::parse("name: [unclosed", "rig.yaml")); });
  EXPECT_NE(e.find("rig.yaml: invalid YAML"), std::string::npos) << e;
  e = expect_error([&] { Rig::load("/nonexistent/rig.yaml"); });
  EXPECT_NE(e.find("not found"), std::string::npos) << e;
}

TEST(ClassSets, BuiltinsLoad) {
  const ClassSet home = ClassSet::builtin("home");
  EXPECT_EQ(home.num_ids(), 14);
  EXPECT_EQ(home.free_id, 0);
  EXPECT_EQ(home.ignore_id, 255);
  EXPECT_EQ(home.evaluated.size(), 12u);
  EXPECT_EQ(home.name_of(7), "window");
  EXPECT_FALSE(home.is_evaluated(13));
  const ClassSet occ = ClassSet::builtin("occ3d");
  EXPECT_EQ(occ.num_ids(), 18);
  EXPECT_EQ(occ.free_id, 17);
  EXPECT_EQ(occ.evaluated.size(), 17u);
  EXPECT_EQ(ClassSet::builtin("industrial").num_ids(), 9);
  EXPECT_EQ(ClassSet::builtin("outdoor").num_ids(), 13);
  EXPECT_THROW(ClassSet::builtin("nope"), InputError);
}

TEST(ClassSets, RejectsGapsAndUnknownKeys) {
  EXPECT_THROW(ClassSet::from_config(ConfigNode::parse(
                   "name: x\nfree_id: 0\nclasses:\n  - {id: 0, name: free}\n  - {id: 2, name: b}\n", "c.yaml")),
               InputError);
  EXPECT_THROW(ClassSet::from_config(ConfigNode::parse(
                   "name: x\nfree_id: 0\nclasses:\n  - {id: 0, name: free, colour: [1, 2, 3]}\n", "c.yaml")),
               InputError);
}

TEST(Grid, IndexAndMetricConversions) {
  const GridSpec g = GridSpec::humanoid();
  EXPECT_EQ(g.dims, Eigen::Vector3i(200, 200, 24));
  EXPECT_EQ(g.flat(1, 2, 3), size_t((1 * 200 + 2) * 24 + 3));
  const auto v = g.voxel_of({-9.95, 0.04, -1.5});
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, Eigen::Vector3i(0, 100, 0));
  EXPECT_FALSE(g.voxel_of({10.0, 0, 0}));  // the upper bound is excluded
  EXPECT_FALSE(g.voxel_of({0, 0, 0.95}));
  EXPECT_LT((g.center(0, 100, 0) - Eigen::Vector3d(-9.95, 0.05, -1.45)).norm(), 1e-12);
  const GridSpec o = GridSpec::occ3d();
  EXPECT_EQ(o.dims, Eigen::Vector3i(200, 200, 16));
  EXPECT_THROW(GridSpec::from_config(ConfigNode::parse("range_m: [0, 0, 0, 1, 1, 1.05]\nvoxel_m: 0.1\n", "g.yaml")),
               InputError);
}
