// Metric values against outputs.json of every reference case (1e-9 relative).
#include <gtest/gtest.h>

#include "golden_util.h"
#include "metrics/confusion.h"
#include "metrics/ray_cast.h"
#include "metrics/ray_iou.h"

using namespace hocc;
using namespace hocc::metrics;
using hocc::test::close_rel;
using hocc::test::num;
using hocc::test::ref_dir;

namespace {

std::vector<int> range_ids(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

void check_miou_case(const std::string& name) {
  const auto dir = ref_dir() / name;
  const Npz in = read_npz(dir / "inputs.npz");
  const auto out = test::read_json(dir / "outputs.json");
  const NpyArray& gt = in.at("sem_gt");
  const size_t S = gt.shape[0];
  const size_t n = gt.num_elements() / S;
  const std::vector<std::pair<std::string, MaskPolicy>> modes = {
      {"camera_mask", MaskPolicy::kCamera}, {"lidar_mask", MaskPolicy::kLidar}, {"no_mask", MaskPolicy::kNone}};
  for (const auto& [key, policy] : modes) {
    ConfusionAccumulator acc(18, 17);
    for (size_t s = 0; s < S; ++s) {
      const auto g = test::sample_u8(gt, s), p = test::sample_u8(in.at("sem_pred"), s);
      const auto mc = test::sample_u8(in.at("mask_camera"), s), ml = test::sample_u8(in.at("mask_lidar"), s);
      acc.update(g.data(), p.data(), mc.data(), ml.data(), n, policy);
    }
    const auto& cv = out[key]["cvpr2023_Metric_mIoU"];
    for (int r = 0; r < 18; ++r)
      for (int c = 0; c < 18; ++c)
        ASSERT_EQ(double(acc.count(r, c)), cv["hist"][r][c].get<double>())
            << name << " " << key << " hist " << r << "," << c;
    const auto res = acc.compute(range_ids(17), NanRule::kCvpr2023);
    for (int c = 0; c < 18; ++c)
      EXPECT_TRUE(close_rel(res.iou[c], num(cv["per_class_iou"][c]))) << key << " class " << c;
    EXPECT_TRUE(close_rel(res.miou * 100, cv["mIoU_unrounded_x100"].get<double>())) << key << " " << res.miou;
    EXPECT_DOUBLE_EQ(std::round(res.miou * 100 * 100) / 100, cv["mIoU_printed"].get<double>());
    const auto& so = out[key]["sparseocc_old_metrics_Metric_mIoU_18"];
    const auto rs = acc.compute(range_ids(17), NanRule::kSparseOcc);
    for (int c = 0; c < 18; ++c)
      EXPECT_TRUE(close_rel(rs.iou[c], num(so["per_class_iou"][c]))) << key << " sparseocc class " << c;
    EXPECT_TRUE(close_rel(rs.miou * 100, so["mIoU_unrounded_x100"].get<double>())) << key;
    const auto& geo = out[key]["sparseocc_old_metrics_Metric_mIoU_2cls_geometric"];
    const auto gh = acc.geometric_hist();
    EXPECT_EQ(double(gh[0]), geo["hist"][0][0].get<double>());
    EXPECT_EQ(double(gh[1]), geo["hist"][0][1].get<double>());
    EXPECT_EQ(double(gh[2]), geo["hist"][1][0].get<double>());
    EXPECT_EQ(double(gh[3]), geo["hist"][1][1].get<double>());
    EXPECT_TRUE(close_rel(res.geometric_iou * 100, geo["IoU_unrounded_x100"].get<double>()));
    EXPECT_TRUE(close_rel(res.free_iou, geo["per_class_iou"][1].get<double>()));
  }
}

struct RayCase {
  std::string name;
  GridSpec grid;
  int num_ids, free_id;
};

struct Cast {
  std::vector<std::vector<RayHit>> gt, pred;
};

Cast cast_case(const RayCase& c, const Npz& in) {
  Cast r;
  const RayPattern pat = RayPattern::sparseocc();
  const NpyArray& gt = in.at("sem_gt");
  for (size_t s = 0; s < gt.shape[0]; ++s) {
    const auto g = test::sample_u8(gt, s), p = test::sample_u8(in.at("sem_pred"), s);
    std::vector<RayHit> hg, hp;
    cast_rays_pair(c.grid, g.data(), p.data(), uint8_t(c.free_id), test::origins_of(in, s), pat, {}, hg, hp);
    r.gt.push_back(std::move(hg));
    r.pred.push_back(std::move(hp));
  }
  return r;
}

void check_ray_values(const RayTally& tally, const nlohmann::json& counts, const nlohmann::json& per_class,
                      const nlohmann::json& main, int n_eval) {
  for (int c = 0; c < tally.num_ids(); ++c) {
    EXPECT_EQ(double(tally.gt_cnt(c)), counts["gt_cnt"][c].get<double>()) << "gt_cnt " << c;
    EXPECT_EQ(double(tally.pred_cnt(c)), counts["pred_cnt"][c].get<double>()) << "pred_cnt " << c;
    for (int t = 0; t < 3; ++t) EXPECT_EQ(double(tally.tp(t, c)), counts["tp_cnt"][t][c].get<double>()) << "tp " << t;
  }
  const auto r = tally.compute(range_ids(n_eval));
  for (int t = 0; t < 3; ++t)
    for (int c = 0; c < n_eval; ++c) EXPECT_TRUE(close_rel(r.iou[t][c], num(per_class[t][c]))) << t << " " << c;
  EXPECT_TRUE(close_rel(r.ray_iou, main["RayIoU"].get<double>())) << r.ray_iou;
  EXPECT_TRUE(close_rel(r.ray_iou_at[0], main["RayIoU@1"].get<double>()));
  EXPECT_TRUE(close_rel(r.ray_iou_at[1], main["RayIoU@2"].get<double>()));
  EXPECT_TRUE(close_rel(r.ray_iou_at[2], main["RayIoU@4"].get<double>()));
}

}  // namespace

TEST(MIoUGolden, Occ3dFull) { check_miou_case("miou_occ3d_full"); }
TEST(MIoUGolden, Occ3dSmall) { check_miou_case("miou_occ3d_small"); }

TEST(RayIoUGolden, Occ3dFullWithRayPQ) {
  const RayCase c{"rayiou_occ3d_full", GridSpec::occ3d(), 18, 17};
  const auto dir = ref_dir() / c.name;
  const Npz in = read_npz(dir / "inputs.npz");
  const auto out = test::read_json(dir / "outputs.json");
  const Cast cast = cast_case(c, in);
  RayTally tally(18, 17, {1, 2, 4});
  // thing classes by name: bicycle 2, bus 3, car 4, construction_vehicle 5, motorcycle 6, pedestrian 7, trailer 9,
  // truck 10
  RayPQTally pq(18, 17, {1, 2, 4}, {2, 3, 4, 5, 6, 7, 9, 10});
  const NpyArray& ig = in.at("inst_gt");
  const NpyArray& ip = in.at("inst_pred");
  const size_t nv = c.grid.num_voxels();
  for (size_t s = 0; s < cast.gt.size(); ++s) {
    tally.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size());
    pq.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size(), ig.data<int32_t>() + s * nv,
              ip.data<int32_t>() + s * nv);
  }
  check_ray_values(tally, out["harness_counts"], out["per_class_iou_thr_1_2_4"], out["main_rayiou"], 17);
  const auto r = pq.compute(range_ids(17));
  EXPECT_TRUE(close_rel(r.ray_pq, out["main_raypq"]["RayPQ"].get<double>())) << r.ray_pq;
  EXPECT_TRUE(close_rel(r.ray_pq_at[0], out["main_raypq"]["RayPQ@1"].get<double>())) << r.ray_pq_at[0];
  EXPECT_TRUE(close_rel(r.ray_pq_at[1], out["main_raypq"]["RayPQ@2"].get<double>()));
  EXPECT_TRUE(close_rel(r.ray_pq_at[2], out["main_raypq"]["RayPQ@4"].get<double>()));
  // merge of per-sample tallies == one run
  RayTally merged;
  RayPQTally merged_pq;
  for (size_t s = cast.gt.size(); s-- > 0;) {
    RayTally one(18, 17, {1, 2, 4});
    one.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size());
    merged.merge(RayTally::from_json(one.to_json(), "test"));
    RayPQTally op(18, 17, {1, 2, 4}, {2, 3, 4, 5, 6, 7, 9, 10});
    op.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size(), ig.data<int32_t>() + s * nv,
              ip.data<int32_t>() + s * nv);
    merged_pq.merge(RayPQTally::from_json(op.to_json(), "test"));
  }
  EXPECT_TRUE(merged == tally);
  EXPECT_TRUE(merged_pq == pq);
}

TEST(RayIoUGolden, Occ3dSmallWithNaNClasses) {
  const RayCase c{"rayiou_occ3d_small", GridSpec::from_range({-8, -8, -1.6}, {8, 8, 1.6}, 0.4), 18, 17};
  const auto dir = ref_dir() / c.name;
  const Npz in = read_npz(dir / "inputs.npz");
  const auto out = test::read_json(dir / "outputs.json");
  const Cast cast = cast_case(c, in);
  RayTally tally(18, 17, {1, 2, 4});
  for (size_t s = 0; s < cast.gt.size(); ++s) tally.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size());
  check_ray_values(tally, out["harness_counts"], out["per_class_iou_thr_1_2_4"], out, 17);
}

TEST(RayIoUGolden, OpenOccChallengeFlow) {
  const RayCase c{"rayiou_openocc_challenge", GridSpec::occ3d(), 17, 16};
  const auto dir = ref_dir() / c.name;
  const Npz in = read_npz(dir / "inputs.npz");
  const Npz mid = read_npz(dir / "intermediate.npz");
  const auto out = test::read_json(dir / "outputs.json");
  const Cast cast = cast_case(c, in);
  const NpyArray& fg = in.at("flow_gt");
  const NpyArray& fp = in.at("flow_pred");
  const size_t nv = c.grid.num_voxels();
  const std::vector<int> flow_ids = {0, 1, 2, 3, 4, 5, 6, 7};
  for (bool server : {false, true}) {
    SCOPED_TRACE(server ? "server float16" : "training-time");
    const auto& ref = out[server ? "server_metric_py_float16" : "training_eval_ray_metrics_py"];
    RayTally tally(17, 16, {1, 2, 4});
    FlowTally flow(17, 16, {1, 2, 4}, flow_ids, 1, server);
    for (size_t s = 0; s < cast.gt.size(); ++s) {
      // the flow columns of the reference rows are the flow at the hit voxel
      if (!server) {
        const NpyArray& rg = mid.at("pcd_gt_" + std::to_string(s));
        const float* r = rg.data<float>();
        for (size_t k = 0; k < cast.gt[s].size(); k += 997) {
          ASSERT_EQ(r[4 * k + 2], fg.data<float>()[s * nv * 2 + 2 * cast.gt[s][k].voxel]);
          ASSERT_EQ(r[4 * k + 3], fg.data<float>()[s * nv * 2 + 2 * cast.gt[s][k].voxel + 1]);
        }
      }
      tally.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size(), nullptr, server);
      flow.update(cast.gt[s].data(), cast.pred[s].data(), cast.gt[s].size(), fg.data<float>() + s * nv * 2,
                  fp.data<float>() + s * nv * 2);
    }
    const auto r = tally.compute(range_ids(16));
    for (int t = 0; t < 3; ++t)
      for (int cl = 0; cl < 16; ++cl)
        EXPECT_TRUE(close_rel(r.iou[t][cl], num(ref["per_class_iou_thr_1_2_4"][t][cl]))) << t << " " << cl;
    EXPECT_TRUE(close_rel(r.ray_iou, ref["RayIoU"].get<double>())) << r.ray_iou;
    const auto f = flow.compute(range_ids(16));
    for (int cl = 0; cl < 16; ++cl)
      EXPECT_TRUE(close_rel(f.ave[cl], num(ref["per_class_ave_thr2"][cl]))) << "AVE class " << cl << " " << f.ave[cl];
    EXPECT_TRUE(close_rel(f.mave, ref["mAVE"].get<double>())) << f.mave;
    const double score = occ_score(r.ray_iou, f.mave);
    EXPECT_TRUE(close_rel(score, ref[server ? "final_Occ_Score" : "occ_score"].get<double>())) << score;
  }
}

TEST(OriginsGolden, EgoPoseDataset) {
  const auto dir = ref_dir() / "ego_pose_origins";
  const Npz in = read_npz(dir / "inputs.npz");
  const Npz mid = read_npz(dir / "intermediate.npz");
  const auto scenes = in.at("scene_name").to_strings();
  const auto lt = in.at("lidar2ego_translation").to_vector<double>();
  const auto lr = in.at("lidar2ego_rotation").to_vector<double>();
  const auto et = in.at("ego2global_translation").to_vector<double>();
  const auto er = in.at("ego2global_rotation").to_vector<double>();
  const size_t n = scenes.size();
  size_t checked = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<Eigen::Matrix4d> G;
    size_t local = 0;
    for (size_t j = 0; j < n; ++j) {
      if (scenes[j] != scenes[i]) continue;
      if (j == i) local = G.size();
      const Eigen::Matrix4d e2g = pose_matrix({et[3 * j], et[3 * j + 1], et[3 * j + 2]},
                                              {er[4 * j], er[4 * j + 1], er[4 * j + 2], er[4 * j + 3]});
      const Eigen::Matrix4d l2e = pose_matrix({lt[3 * j], lt[3 * j + 1], lt[3 * j + 2]},
                                              {lr[4 * j], lr[4 * j + 1], lr[4 * j + 2], lr[4 * j + 3]});
      G.push_back(e2g * l2e);
    }
    const Eigen::Matrix4d E = pose_matrix({lt[3 * i], lt[3 * i + 1], lt[3 * i + 2]},
                                          {lr[4 * i], lr[4 * i + 1], lr[4 * i + 2], lr[4 * i + 3]});
    const auto o = ego_pose_origins(G, local, E, 39.0, 8);
    char key[32];
    std::snprintf(key, sizeof key, "origins_%02zu", i);
    const NpyArray& ref = mid.at(key);
    ASSERT_EQ(o.size(), ref.shape[0]) << key;
    const auto rv = ref.to_vector<double>();
    for (size_t t = 0; t < o.size(); ++t)
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(o[t][a], rv[3 * t + a], 1e-12) << key << " origin " << t;
        EXPECT_TRUE(close_rel(o[t][a], rv[3 * t + a], 1e-9)) << key << " origin " << t;
      }
    ++checked;
  }
  EXPECT_EQ(checked, 20u);
}
