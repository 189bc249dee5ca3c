// RayPQ in a whole evaluation: instances of a semantic prediction as connected components, the
// ground truth's instances from labels.npz, exact shard merging, and no RayPQ without instances.
#include <gtest/gtest.h>

#include "common/scored_results.h"
#include "common/test_util.h"
#include "core/occupancy.h"
#include "metrics/evaluator.h"
#include "metrics/instances.h"

using namespace hocc;
using namespace hocc::metrics;

TEST(Instances, ComponentsOfEachThingClassInScanOrder) {
  // 3 x 2 x 2, x-major: flat = (i * 2 + j) * 2 + k.
  const Eigen::Vector3i dims(3, 2, 2);
  std::vector<uint8_t> s(12, 0);
  s[0] = s[1] = 1;   // (0,0,0) (0,0,1): class 1, one component
  s[3] = 2;          // (0,1,1): class 2 touches (0,0,1) but is another class
  s[8] = s[11] = 1;  // (2,0,0) and (2,1,1): class 1, only diagonal: two components
  s[5] = 4;          // (1,0,1): a stuff class, no instance
  const std::vector<int32_t> inst = connected_instances(s.data(), dims, {1, 2});
  const std::vector<int32_t> expect{1, 1, 0, 2, 0, 0, 0, 0, 3, 0, 0, 4};
  EXPECT_EQ(inst, expect);
  EXPECT_EQ(connected_instances(s.data(), dims, {}), std::vector<int32_t>(12, 0));
}

namespace {

// 16 x 16 x 4 voxels of 0.25 m around the origin: a wall ring (stuff, class 2) and two pedestrians
// (thing, class 1) of ground-truth instance ids 5 and 9.
struct Scene {
  MetricConfig cfg;
  std::vector<uint8_t> sem;
  std::vector<int32_t> inst;
};

Scene scene() {
  Scene s;
  s.cfg.preset = "tiny";
  s.cfg.grid = GridSpec::from_range({-2, -2, 0}, {2, 2, 1}, 0.25);
  s.cfg.class_names = {"free", "pedestrian", "wall"};
  s.cfg.free_id = 0;
  s.cfg.evaluated = {1, 2};
  s.cfg.mask = MaskPolicy::kNone;
  s.cfg.thing_ids = {1};
  s.cfg.bootstrap_resamples = 20;
  const GridSpec& g = s.cfg.grid;
  s.sem.assign(g.num_voxels(), 0);
  s.inst.assign(g.num_voxels(), 0);
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 4; ++k) {
        const size_t v = g.flat(i, j, k);
        if (i == 0 || j == 0 || i == 15 || j == 15) s.sem[v] = 2;
        const bool a = i >= 10 && i <= 11 && j >= 7 && j <= 8, b = i >= 3 && i <= 4 && j >= 4 && j <= 5;
        if (a || b) {
          s.sem[v] = 1;
          s.inst[v] = a ? 5 : 9;
        }
      }
  return s;
}

// Four frames of the scene with `pred`; the prediction's instances are `inst_pred` when given, else
// its components.
nlohmann::json evaluate(const Scene& s, const std::vector<uint8_t>& pred, bool gt_instances, int shard = 0, int of = 1,
                        const int32_t* inst_pred = nullptr) {
  const auto fill = [&](int f, FrameInput& in) {
    in.gt = s.sem.data();
    in.pred = pred.data();
    in.inst_gt = gt_instances ? s.inst.data() : nullptr;
    in.inst_pred = inst_pred;
    in.origins = {{0.1 * f, 0.05, 0.5}};
  };
  return test::evaluate_frames(s.cfg, 4, 2, fill, shard, of);
}

}  // namespace

TEST(EvaluatorRayPQ, PerfectSemanticsScoreOneAMissingPersonLessAndShardsMergeExactly) {
  const Scene s = scene();
  const nlohmann::json perfect = evaluate(s, s.sem, true);
  ASSERT_TRUE(perfect.contains("RayPQ")) << perfect["frames"].dump();
  EXPECT_DOUBLE_EQ(perfect["RayPQ"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(perfect["RayPQ_per_class"]["1"]["pedestrian"].get<double>(), 1.0);
  EXPECT_EQ(perfect["frames"]["with_instances"].get<int>(), 4);
  EXPECT_FALSE(perfect["ci95"]["RayPQ"].is_null());

  // One pedestrian predicted as free: its rays see the wall behind, so pedestrian loses a true
  // positive (PQ 2/3 with one TP and one FN) and the wall gains false positives.
  std::vector<uint8_t> missing = s.sem;
  for (size_t v = 0; v < missing.size(); ++v)
    if (s.inst[v] == 9) missing[v] = 0;
  const nlohmann::json partial = evaluate(s, missing, true);
  EXPECT_NEAR(partial["RayPQ_per_class"]["1"]["pedestrian"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_LT(partial["RayPQ"].get<double>(), 1.0);

  // The same counts through two shards and a merge, to the byte.
  const nlohmann::json merged =
      Evaluator::merge_results({evaluate(s, missing, true, 0, 2), evaluate(s, missing, true, 1, 2)}, {"a", "b"})
          .result();
  EXPECT_EQ(merged.dump(), partial.dump());

  // Without the ground truth's instances there is no RayPQ (not a 0, not a guess).
  const nlohmann::json none = evaluate(s, s.sem, false);
  EXPECT_FALSE(none.contains("RayPQ"));
  EXPECT_EQ(none["frames"]["with_instances"].get<int>(), 0);
  EXPECT_FALSE(none["counts"]["total"].contains("ray_pq"));
}

// Ids are only names: any int32 gives the same RayPQ (no table sized by the largest id, no pred id
// colliding in the reference's combined key at 65536).
TEST(EvaluatorRayPQ, HugeInstanceIdsGiveTheSameResult) {
  Scene s = scene();
  std::vector<uint8_t> missing = s.sem;
  for (size_t v = 0; v < missing.size(); ++v)
    if (s.inst[v] == 9) missing[v] = 0;
  const nlohmann::json small = evaluate(s, missing, true);
  for (int32_t& id : s.inst)
    if (id) id = id == 5 ? 2000000000 : 70000;
  std::vector<int32_t> shifted = connected_instances(missing.data(), s.cfg.grid.dims, s.cfg.thing_ids);
  for (int32_t& id : shifted)
    if (id) id += 65535;  // pred ids past the reference's key offset
  const nlohmann::json huge = evaluate(s, missing, true, 0, 1, shifted.data());
  for (const char* k : {"RayPQ", "RayPQ@1", "RayPQ_per_class"}) EXPECT_EQ(small[k], huge[k]) << k;
}

TEST(EvaluatorRayPQ, InstancesRoundTripThroughLabelsNpzAndBadOnesAreErrors) {
  const Scene s = scene();
  const test::TempDir tmp("raypq");
  const auto& dir = tmp.dir;
  OccupancyFrame o;
  o.dims = s.cfg.grid.dims;
  o.semantics = s.sem;
  o.instances = s.inst;
  write_occupancy(dir / "labels.npz", o);
  EXPECT_EQ(read_occupancy(dir / "labels.npz", o.dims, false).instances, s.inst);
  o.instances.assign(o.semantics.size(), 0);
  o.instances[3] = -1;
  write_occupancy(dir / "bad.npz", o);
  EXPECT_NE(test::error_of([&] {
              read_occupancy(dir / "bad.npz", o.dims, false);
            }).find("bad.npz: 'instances' holds a negative id"),
            std::string::npos);
  o.instances.clear();
  write_occupancy(dir / "plain.npz", o);
  EXPECT_TRUE(read_occupancy(dir / "plain.npz", o.dims, false).instances.empty());
}

TEST(EvaluatorRayPQ, ThingClassesAreCheckedByName) {
  const test::TempDir tmp("things");
  const auto& dir = tmp.dir;
  const std::string base =
      "grid: {range_m: [-2, -2, 0, 2, 2, 1], voxel_m: 0.5}\nclasses: {names: [free, person, wall], free_id: 0}\n"
      "mask: none\nrays:\n  things: ";
  const std::vector<std::pair<std::string, std::string>> cases = {{"[person]", ""},
                                                                  {"[car]", "'car' is not a class name"},
                                                                  {"[person, person]", "'person' is listed twice"},
                                                                  {"[free]", "the free class cannot be a thing class"}};
  for (const auto& [things, msg] : cases) {
    std::ofstream(dir / "m.yaml") << base << things << "\n";
    if (msg.empty()) {
      const MetricConfig c = MetricConfig::load(dir / "m.yaml");
      EXPECT_EQ(c.thing_ids, std::vector<int>{1});
      EXPECT_EQ(MetricConfig::from_json(c.to_json(), "x").thing_ids, c.thing_ids);
      continue;
    }
    const std::string e = test::error_of([&] { MetricConfig::load(dir / "m.yaml"); });
    EXPECT_NE(e.find(msg), std::string::npos) << e;
    EXPECT_NE(e.find("things"), std::string::npos) << e;
  }
}
