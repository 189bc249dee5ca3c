// The regression gate against hand-made results: each rule at, just past and well past its
// threshold, '*' expansion, undefined (null) metrics, comparability and config errors.
#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/gate/gate.h"
#include "common/test_util.h"

namespace hocc::gate {
namespace {

using nlohmann::json;

json result(double miou, json floor_iou, double free_iou, const std::string& mask = "camera", int frames = 72) {
  return {{"format", "hocc-metrics-result/1"},
          {"preset", "humanoid"},
          {"config", {{"mask", mask}, {"grid", {200, 200, 24}}}},
          {"frames", {{"evaluated", frames}, {"clips", 2}}},
          {"mIoU", miou},
          {"RayIoU", 0.04},
          {"IoU", {{"floor", floor_iou}, {"free", free_iou}, {"a/b~c", 0.1}}},
          {"bands", {{"0-2m", {{"mIoU", 0.06}}}}}};
}

GateConfig cfg(const std::string& yaml) { return parse_gate_config(yaml, "gate.yaml"); }

using test::error_of;

TEST(Gate, DropThresholdInPercentagePoints) {
  const GateConfig c = cfg("checks:\n  - metric: mIoU\n    max_drop_pp: 0.5\n");
  const json base = result(0.0500, 0.42, 0.85);
  // Exactly 0.5 pp lower passes (the rule is <=), 0.51 pp fails, a rise passes.
  EXPECT_TRUE(run_gate(c, base, "b.json", result(0.0450, 0.42, 0.85), "r.json").pass);
  const GateOutcome past = run_gate(c, base, "b.json", result(0.0449, 0.42, 0.85), "r.json");
  ASSERT_EQ(past.checks.size(), 1u);
  EXPECT_FALSE(past.pass);
  EXPECT_EQ(past.failed(), 1u);
  EXPECT_NE(past.checks[0].reason.find("dropped 0.51 pp"), std::string::npos) << past.checks[0].reason;
  EXPECT_TRUE(run_gate(c, base, "b.json", result(0.09, 0.42, 0.85), "r.json").pass);
  const json j = past.to_json();
  EXPECT_EQ(j["format"], "hocc-gate/1");
  EXPECT_FALSE(j["pass"].get<bool>());
  EXPECT_NEAR(j["checks"][0]["delta_pp"].get<double>(), -0.51, 1e-9);
  EXPECT_NE(past.format_table().find("gate: FAIL (1 of 1 checks"), std::string::npos) << past.format_table();
}

TEST(Gate, FloorInPercent) {
  const GateConfig c = cfg("checks:\n  - metric: IoU/free\n    min_pct: 80\n");
  const json base = result(0.05, 0.42, 0.90);
  EXPECT_TRUE(run_gate(c, base, "b", result(0.05, 0.42, 0.80), "r").pass);
  const GateOutcome g = run_gate(c, base, "b", result(0.05, 0.42, 0.7999), "r");
  EXPECT_FALSE(g.pass);
  EXPECT_NE(g.checks[0].reason.find("below the floor 80.00 %"), std::string::npos) << g.checks[0].reason;
}

TEST(Gate, StarExpandsOverTheBaselinesKeysWithEscaping) {
  const GateConfig c = cfg("checks:\n  - metric: IoU/*\n    max_drop_pp: 1\n");
  const GateOutcome g = run_gate(c, result(0.05, 0.42, 0.85), "b", result(0.05, 0.40, 0.85), "r");
  ASSERT_EQ(g.checks.size(), 3u);
  // nlohmann's objects iterate in key order.
  EXPECT_EQ(g.checks[0].metric, "IoU/a~1b~0c");
  EXPECT_EQ(g.checks[1].metric, "IoU/floor");
  EXPECT_FALSE(g.checks[1].pass);  // 2 pp drop
  EXPECT_TRUE(g.checks[0].pass);
  EXPECT_TRUE(g.checks[2].pass);
}

TEST(Gate, UndefinedMetrics) {
  const GateConfig c = cfg("checks:\n  - metric: IoU/floor\n    max_drop_pp: 1\n");
  // Undefined in both: nothing to compare, passes with a note.
  GateOutcome g = run_gate(c, result(0.05, nullptr, 0.85), "b", result(0.05, nullptr, 0.85), "r");
  EXPECT_TRUE(g.pass);
  EXPECT_EQ(g.checks[0].reason, "undefined in both");
  // Defined in the baseline only: the class disappeared, a failure.
  g = run_gate(c, result(0.05, 0.42, 0.85), "b", result(0.05, nullptr, 0.85), "r");
  EXPECT_FALSE(g.pass);
  // Defined in the result only: no drop to check.
  g = run_gate(c, result(0.05, nullptr, 0.85), "b", result(0.05, 0.1, 0.85), "r");
  EXPECT_TRUE(g.pass);
  EXPECT_NE(g.format_table().find("n/a"), std::string::npos);
}

TEST(Gate, IncomparableResultsAreInputErrorsNamingTheField) {
  const GateConfig c = cfg("checks:\n  - metric: mIoU\n    max_drop_pp: 1\n");
  std::string e =
      error_of([&] { run_gate(c, result(0.05, 0.4, 0.8), "b.json", result(0.05, 0.4, 0.8, "lidar"), "r.json"); });
  EXPECT_NE(e.find("'config/mask' differs"), std::string::npos) << e;
  EXPECT_NE(e.find("r.json"), std::string::npos) << e;
  e = error_of([&] { run_gate(c, result(0.05, 0.4, 0.8), "b.json", result(0.05, 0.4, 0.8, "camera", 71), "r.json"); });
  EXPECT_NE(e.find("'frames/evaluated' differs"), std::string::npos) << e;
  // Frame counts may be allowed to differ.
  const GateConfig loose = cfg("checks:\n  - metric: mIoU\n    max_drop_pp: 1\nsame_frames: false\n");
  EXPECT_TRUE(run_gate(loose, result(0.05, 0.4, 0.8), "b", result(0.05, 0.4, 0.8, "camera", 71), "r").pass);
  // A metric that is not there, or not a number.
  const GateConfig missing = cfg("checks:\n  - metric: bands/0-2m/RayIoU\n    max_drop_pp: 1\n");
  e = error_of([&] { run_gate(missing, result(0.05, 0.4, 0.8), "b.json", result(0.05, 0.4, 0.8), "r.json"); });
  EXPECT_NE(e.find("b.json: no metric 'bands/0-2m/RayIoU'"), std::string::npos) << e;
  const GateConfig object = cfg("checks:\n  - metric: bands\n    max_drop_pp: 1\n");
  e = error_of([&] { run_gate(object, result(0.05, 0.4, 0.8), "b.json", result(0.05, 0.4, 0.8), "r.json"); });
  EXPECT_NE(e.find("'bands' is not a number"), std::string::npos) << e;
  // One shard of an evaluation is refused on either side.
  nlohmann::json shard = result(0.05, 0.4, 0.8);
  shard["shard"] = "0/2";
  e = error_of([&] { run_gate(c, result(0.05, 0.4, 0.8), "b.json", shard, "r.json"); });
  EXPECT_NE(e.find("r.json: shard: one shard"), std::string::npos) << e;
  e = error_of([&] { run_gate(c, shard, "b.json", result(0.05, 0.4, 0.8), "r.json"); });
  EXPECT_NE(e.find("b.json: shard: one shard"), std::string::npos) << e;
}

TEST(Gate, BadConfigsNameTheKey) {
  EXPECT_NE(error_of([] { cfg("checks:\n  - metric: mIoU\n"); }).find("max_drop_pp and/or min_pct"), std::string::npos);
  EXPECT_NE(error_of([] { cfg("checks:\n  - metric: mIoU\n    max_drop_pp: -1\n"); }).find("max_drop_pp"),
            std::string::npos);
  EXPECT_NE(error_of([] { cfg("checks:\n  - metric: mIoU\n    min_pct: 101\n"); }).find("min_pct"), std::string::npos);
  EXPECT_NE(error_of([] { cfg("checks:\n  - metric: mIoU\n    max_drop: 1\n"); }).find("max_drop"), std::string::npos);
  EXPECT_NE(error_of([] { cfg("checks:\n  - metric: /mIoU\n    max_drop_pp: 1\n"); }).find("metric"),
            std::string::npos);
  EXPECT_NE(error_of([] { cfg("checks: []\n"); }).find("at least one check"), std::string::npos);
  EXPECT_NE(error_of([] { cfg("chekcs: []\n"); }).find("gate.yaml"), std::string::npos);
  EXPECT_NE(error_of([] { load_gate_config("/nonexistent/gate.yaml"); }).find("/nonexistent/gate.yaml"),
            std::string::npos);
}

}  // namespace
}  // namespace hocc::gate
