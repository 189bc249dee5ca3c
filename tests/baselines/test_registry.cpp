// The model registry: every model of the build is there with its display name and sensors, a
// built model reports the sensors its config chose, an unknown name is an input error that lists
// the known ones; the shipped configs of the baselines build, the paper ones at the report's size.
#include <gtest/gtest.h>

#include <cmath>

#include "baselines/baselines.h"
#include "core/config.h"
#include "core/error.h"
#include "models/model.h"
#include "models/test_util.h"

namespace hocc::baselines {
namespace {

TEST(ModelRegistry, EveryModelHasADisplayNameAndModality) {
  register_baselines();
  const std::vector<std::string> names = models::registered_models();
  for (const char* want : {"humanoidocc", "bevdet", "bevfusion", "fbocc", "prior", "lidar_sweep"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  const std::vector<std::string> modalities{"camera", "lidar", "camera+lidar", "none"};
  for (const std::string& n : names) {
    const models::ModelEntry e = models::model_entry(n);
    EXPECT_EQ(e.name, n);
    EXPECT_FALSE(e.display_name.empty()) << n;
    EXPECT_NE(std::find(modalities.begin(), modalities.end(), e.modality), modalities.end()) << n << ": " << e.modality;
    EXPECT_TRUE(bool(e.factory)) << n;
  }
  EXPECT_EQ(models::model_entry("bevfusion").display_name, "BEVFusion");
  EXPECT_EQ(models::model_entry("humanoidocc").display_name, "HumanoidOcc");
  EXPECT_EQ(models::model_entry("fbocc").display_name, "FB-OCC");
}

TEST(ModelRegistry, ABuiltModelReportsItsConfiguredSensors) {
  register_baselines();
  const models::ModelContext ctx = models::testing::tiny_context();
  auto m = models::create_model(
      ConfigNode::parse(
          "model: humanoidocc\nnetwork:\n  modality: lidar\n  past_frames: 0\n  output_stride: 2\n"
          "  second: {channels: [8], layers: [1], strides: [1], up_strides: [1], up_channels: 8}\n"
          "  query_channels: 8\n  cross_attention: {channels: 8, heads: 2}\n  pfn_channels: 8\n"
          "  fused_channels: 8\n  bev_encoder: {channels: [8, 8, 8], blocks: [1, 1, 1], neck_mid: 8, out_channels: 8}\n"
          "  head: {height_channels: 2}\n",
          "m.yaml"),
      ctx);
  EXPECT_EQ(m->modality(), "lidar");
  auto prior = models::create_model(ConfigNode::parse("model: prior\nnetwork: {}\n", "p.yaml"), ctx);
  EXPECT_EQ(prior->modality(), "none");
}

TEST(ModelRegistry, UnknownNameListsTheKnownOnes) {
  register_baselines();
  try {
    models::create_model(ConfigNode::parse("model: fbocc9\n", "m.yaml"), models::ModelContext{GridSpec{}, 4});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("m.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("fbocc9"), std::string::npos) << what;
    EXPECT_NE(what.find("bevfusion"), std::string::npos) << what;
  }
  EXPECT_THROW(models::model_entry("fbocc9"), InputError);
}

TEST(ModelRegistry, ShippedBaselineConfigsBuildThePaperOnesAtTheReportsSize) {
  register_baselines();
  const models::ModelContext ctx = models::testing::home_context();
  EXPECT_EQ(models::count_parameters(*models::load_model(models::testing::model_config_path("bevdet_small.yaml"), ctx)),
            1301690);
  EXPECT_EQ(
      models::count_parameters(*models::load_model(models::testing::model_config_path("bevfusion_small.yaml"), ctx)),
      1020986);
  EXPECT_EQ(models::count_parameters(*models::load_model(models::testing::model_config_path("fbocc_small.yaml"), ctx)),
            1893326);
  // The paper configurations: exact counts at 14 classes, and within `tol` of the report's totals.
  auto expect_paper = [&](const char* config, int64_t exact, double report, double tol) {
    const int64_t n = models::count_parameters(*models::load_model(models::testing::model_config_path(config), ctx));
    EXPECT_EQ(n, exact) << config;
    EXPECT_LT(std::abs(double(n) - report) / report, tol) << config << ": " << n;
  };
  expect_paper("bevfusion_paper.yaml", 60045430, 60.6e6, 0.02);
  expect_paper("fbocc_paper.yaml", 76423992, 76.8e6, 0.02);
  expect_paper("bevdet_paper.yaml", 75367020, 75.37e6, 0.01);  // the report's BEVDet4D-Depth
}

}  // namespace
}  // namespace hocc::baselines
