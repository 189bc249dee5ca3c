// The training / inference runners: schedule and learning-rate curve, the frame loader (LiDAR in
// the ego frame, de-skew, head tilt), overfitting a two-frame dataset end to end (train, predict,
// mIoU by a direct confusion count), exact resume, TorchScript stand-in, bad-input errors.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <torch/script.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/config.h"
#include "data/dataset.h"
#include "eval/runner/frames.h"
#include "eval/runner/run_model.h"
#include "eval/runner/runner.h"
#include "common/test_util.h"
#include "common/paths.h"

namespace fs = std::filesystem;

namespace hocc::runner {
namespace {

const fs::path kConfigs = fs::path(hocc::test::source_dir()) / "configs";

using test::error_of;
using test::temp_dir;

// A 3.2 x 3.2 x 0.8 m grid (32 x 32 x 8 at 0.1 m) with a floor (class 1) and a box (class 2, 3
// in the second frame of each clip); LiDAR points on the occupied voxels' surfaces; the humanoid
// rig at 1/8 resolution with textured images. `clips` clips of `frames` frames, walking along x.
struct TinySet {
  fs::path root;
  GridSpec grid = GridSpec::from_range(Eigen::Vector3d(-1.6, -1.6, -0.4), Eigen::Vector3d(1.6, 1.6, 0.4), 0.1);
  std::vector<OccupancyFrame> labels;  // per written frame, in order
  TinySet(const std::string& tag, int clips, int frames, bool write_labels = true) {
    root = temp_dir(tag);
    Rig rig = Rig::load(kConfigs / "rig" / "humanoid_head.yaml");
    for (auto& c : rig.cameras) c.model = c.model.scaled(0.125);
    DatasetMeta meta;
    meta.name = "tiny_runner";
    meta.scene_type = "home";
    for (int c = 0; c < clips; ++c) meta.clips.push_back("clip_" + std::to_string(c));
    meta.splits = {{"train", meta.clips}, {"val", {meta.clips.back()}}};
    DatasetWriter w(root, meta, kConfigs / "classes" / "home.yaml", grid, rig);
    const Transform T_lidar_from_ego = rig.lidar.T_ego_from_lidar.inverse();
    for (int c = 0; c < clips; ++c) {
      ClipInfo ci;
      ci.name = meta.clips[size_t(c)];
      for (int f = 0; f < frames; ++f) {
        FrameInfo fi;
        char id[16];
        std::snprintf(id, sizeof id, "%06d", f);
        fi.id = id;
        fi.timestamp_s = 0.1 * f;
        fi.T_world_from_ego = make_transform_rpy({0.05 * f, 0, 1.5}, 0, 0, 0);
        fi.T_world_from_ego_odom = fi.T_world_from_ego;
        ci.frames.push_back(fi);
        const int k = (c + f) % 2;
        OccupancyFrame occ = OccupancyFrame::empty(grid, 0);
        occ.mask_camera.assign(occ.size(), 1);
        occ.mask_lidar.assign(occ.size(), 1);
        LidarSweep sw;
        cv::RNG rng(uint64_t(100 + 10 * c + f));
        for (int x = 0; x < 32; ++x)
          for (int y = 0; y < 32; ++y)
            for (int z = 0; z < 8; ++z) {
              int cls = 0;
              if (z < 2) cls = 1;
              else if (x >= 8 + 10 * k && x < 16 + 10 * k && y >= 4 && y < 14 && z < 6) cls = 2 + k;
              occ.semantics[grid.flat(x, y, z)] = uint8_t(cls);
              if (cls == 0) continue;
              for (int r = 0; r < 2; ++r) {
                const Eigen::Vector3d p_ego =
                    grid.min_m + grid.voxel_m * Eigen::Vector3d(x + rng.uniform(0.0, 1.0), y + rng.uniform(0.0, 1.0),
                                                                z + rng.uniform(0.0, 1.0));
                sw.push_back((T_lidar_from_ego * p_ego).cast<float>(), cls == 1 ? 0.2f : 0.4f + 0.2f * k, 0, 0.0f,
                             uint8_t(cls), 0);
              }
            }
        w.write_lidar(ci.name, fi.id, sw);
        for (const auto& cam : rig.cameras) {
          cv::Mat img(cam.model.height, cam.model.width, CV_8UC3);
          cv::randu(img, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
          w.write_image(ci.name, fi.id, cam.name, img);
        }
        labels.push_back(occ);
        if (write_labels) write_occupancy(root / ci.name / fi.id / "labels.npz", occ);
      }
      w.write_clip(ci);
    }
  }
  ~TinySet() { fs::remove_all(root); }
};

// The tiny HumanoidOcc of the models tests, with a train section.
std::string tiny_config(const std::string& train, double dropout = 0.0) {
  return "model: humanoidocc\nseed: 3\nnetwork:\n"
         "  modality: both\n  past_frames: 1\n  image_size: [64, 48]\n  output_stride: 2\n"
         "  image_backbone: {block: basic, layers: [1, 1, 1, 1], widths: [8, 8, 16, 16], stem_channels: 8, "
         "stem_kernel: 3, out_stages: [2, 3]}\n"
         "  fpn: {out_channels: 16, num_outs: 1}\n"
         "  pillars: {max_points: 8, max_pillars: 1000}\n  pfn_channels: 8\n"
         "  second: {channels: [8, 16, 16], layers: [0, 1, 1], strides: [1, 2, 2], up_strides: [1, 2, 4], "
         "up_channels: 8}\n"
         "  query_channels: 16\n"
         "  cross_attention: {channels: 16, heads: 2, levels: 1, points_per_anchor: 2, z_anchors_m: [-0.2, 0.2], "
         "dropout: " +
         std::to_string(dropout) +
         "}\n"
         "  fused_channels: 16\n"
         "  bev_encoder: {channels: [8, 16, 16], blocks: [1, 1, 1], neck_mid: 16, out_channels: 16}\n"
         "  head: {height_channels: 4, blocks3d: 1}\n"
         "loss: {focal: 1.0, lovasz: 1.0, sem_scal: 1.0, geo_scal: 1.0}\n"
         "train:\n" +
         train;
}

fs::path write_config(const fs::path& dir, const std::string& text) {
  fs::create_directories(dir);
  const fs::path p = dir / "model.yaml";
  write_file_atomically(p, text);
  return p;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> r;
    size_t a = 0;
    while (true) {
      const size_t b = line.find(',', a);
      r.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    rows.push_back(r);
  }
  return rows;
}

// ------------------------------------------------------------------ schedule

TEST(Schedule, EveryFrameOncePerEpochInClipOrderWithSequenceStarts) {
  const std::vector<int> n = {3, 5, 2, 4};
  const auto s = epoch_schedule(n, 1, 7, 0, true);
  ASSERT_EQ(s.size(), 14u);
  std::vector<int> seen(4, 0);
  for (size_t t = 0; t < s.size(); ++t) {
    ASSERT_EQ(s[t].size(), 1u);
    const StepItem& it = s[t][0];
    EXPECT_EQ(it.sequence_start, it.frame == 0);
    if (t > 0 && !it.sequence_start) {  // consecutive frames of one clip
      EXPECT_EQ(it.clip, s[t - 1][0].clip);
      EXPECT_EQ(it.frame, s[t - 1][0].frame + 1);
    }
    ++seen[size_t(it.clip)];
  }
  EXPECT_EQ(seen, n);
  EXPECT_EQ(epoch_schedule(n, 1, 7, 0, true), s);  // deterministic
  bool differs = false;
  for (int e = 1; e < 6; ++e) differs |= epoch_schedule(n, 1, 7, e, true) != s;
  EXPECT_TRUE(differs) << "the clip order should change between epochs";
  const auto plain = epoch_schedule(n, 1, 7, 0, false);
  EXPECT_EQ(plain[3][0].clip, 1);  // unshuffled: clip 0 then clip 1
}

TEST(Schedule, StreamsAreBalancedAndWrapWithASequenceStart) {
  const auto s = epoch_schedule({4, 4, 2}, 2, 1, 0, false);
  // stream 0: clip 0 (4) + clip 2 (2) = 6; stream 1: clip 1 (4), wraps for 2 steps.
  ASSERT_EQ(s.size(), 6u);
  for (const auto& step : s) ASSERT_EQ(step.size(), 2u);
  EXPECT_EQ(s[4][0].clip, 2);
  EXPECT_TRUE(s[4][0].sequence_start);
  EXPECT_EQ(s[4][1].clip, 1);
  EXPECT_EQ(s[4][1].frame, 0);
  EXPECT_TRUE(s[4][1].sequence_start);
}

TEST(Schedule, WarmupThenCosine) {
  TrainSettings t;
  t.lr = 1e-3;
  t.warmup_steps = 10;
  t.min_lr_ratio = 0.01;
  EXPECT_NEAR(learning_rate(t, 0, 110), 1e-4, 1e-12);
  EXPECT_NEAR(learning_rate(t, 9, 110), 1e-3, 1e-12);
  EXPECT_NEAR(learning_rate(t, 10, 110), 1e-3, 1e-12);
  EXPECT_NEAR(learning_rate(t, 109, 110), 1e-5, 1e-12);
  EXPECT_NEAR(learning_rate(t, 60, 111), 0.5 * (1e-3 + 1e-5), 1e-12);  // half-way through the cosine
  EXPECT_NEAR(learning_rate(t, 110, 111), 1e-5, 1e-12);
  for (int s = 11; s < 110; ++s) EXPECT_LE(learning_rate(t, s, 110), learning_rate(t, s - 1, 110));
}

TEST(Schedule, TrainSectionErrorsNameTheKey) {
  auto err = [](const std::string& yaml) {
    return error_of([&] { TrainSettings::from_config(ConfigNode::parse(yaml, "m.yaml").child("train")); });
  };
  EXPECT_NE(err("train: {lr: 0.001, epochz: 3}").find("train.epochz"), std::string::npos);
  EXPECT_NE(err("train: {lr: -1}").find("train.lr"), std::string::npos);
  EXPECT_NE(err("train: {label_mask: radar}").find("train.label_mask"), std::string::npos);
  EXPECT_NE(err("train: {batch_size: 0}").find("train.batch_size"), std::string::npos);
  EXPECT_NE(err("train: {ema_decay: 1.0}").find("train.ema_decay"), std::string::npos);
  const TrainSettings s = TrainSettings::from_config(
      ConfigNode::parse("train: {lr: 0.002, epochs: 3, betas: [0.8, 0.99], label_mask: none}", "m").child("train"));
  EXPECT_EQ(s.epochs, 3);
  EXPECT_DOUBLE_EQ(s.beta1, 0.8);
  EXPECT_EQ(s.label_mask, "none");
}

// ------------------------------------------------------------------ loader

TEST(Loader, LidarInEgoFrameDeskewedAndCamerasWithHeadTilt) {
  TinySet t("loader", 1, 2);
  // Rewrite frame 1 with a head tilt and a single point captured 50 ms before the frame while
  // the robot moved 0.1 m along x between the frames.
  Dataset d0 = Dataset::open(t.root);
  const fs::path cj = t.root / "clip_0" / "clip.json";
  auto j = nlohmann::json::parse(read_file(cj));
  ClipInfo ci = d0.clip("clip_0");
  ci.frames[1].T_world_from_ego_odom = make_transform_rpy({0.1, 0, 1.5}, 0, 0, 0);
  ci.frames[1].T_ego_from_rig = make_transform_rpy({0, 0, 0}, 0, 0.1, 0);
  {
    DatasetMeta meta = d0.meta();
    // Write the clip file through a writer on a copy, then move it over.
    const fs::path tmp = temp_dir("loader_w");
    DatasetWriter w(tmp, meta, kConfigs / "classes" / "home.yaml", d0.grid(), d0.rig());
    w.write_clip(ci);
    fs::copy_file(tmp / "clip_0" / "clip.json", cj, fs::copy_options::overwrite_existing);
    fs::remove_all(tmp);
  }
  const Dataset d = Dataset::open(t.root);
  const Transform T_ego_from_lidar = d.rig().lidar.T_ego_from_lidar;
  LidarSweep sw;
  const Eigen::Vector3d p_lidar(1.0, 0.5, -0.3);
  sw.push_back(p_lidar.cast<float>(), 0.5f, 0, -0.05f, 1, 0);
  sw.push_back(p_lidar.cast<float>(), 1.5f, 0, 0.0f, 1, 0);  // intensity clamped to 1
  write_pcd(t.root / "clip_0" / "000001" / "lidar.pcd", sw);
  LoaderOptions lo;
  lo.image_size = {64, 48};
  lo.output_stride = 2;
  lo.label_mask = "none";
  FrameLoader l(d, {"clip_0"}, lo);
  torch::Tensor pts = l.lidar_points(0, 1);
  ASSERT_EQ(pts.sizes(), (std::vector<int64_t>{2, 4}));
  // Capture at t = 0.05 s: odometry x = 0.05 (halfway), tilt halfway (pitch 0.05).
  const Transform T_tilt_half = make_transform_rpy({0, 0, 0}, 0, 0.05, 0);
  const Eigen::Vector3d expect0 = Eigen::Vector3d(-0.05, 0, 0) + T_tilt_half * (T_ego_from_lidar * p_lidar);
  const Transform T_tilt = make_transform_rpy({0, 0, 0}, 0, 0.1, 0);
  const Eigen::Vector3d expect1 = T_tilt * (T_ego_from_lidar * p_lidar);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(pts[0][k].item<float>(), expect0[k], 1e-4) << k;
    EXPECT_NEAR(pts[1][k].item<float>(), expect1[k], 1e-4) << k;
  }
  EXPECT_FLOAT_EQ(pts[1][3].item<float>(), 1.0f);
  FrameSample s = l.load(0, 1);
  ASSERT_EQ(s.images.sizes(), (std::vector<int64_t>{int64_t(d.rig().cameras.size()), 3, 48, 64}));
  const Eigen::Matrix4d Tc = (T_tilt * d.rig().cameras[2].T_ego_from_cam).matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(s.T_ego_from_cam[2][r][c].item<double>(), Tc(r, c), 1e-12);
  EXPECT_NEAR(s.T_world_from_ego[0][3].item<double>(), 0.1, 1e-12);
  ASSERT_EQ(s.target.sizes(), (std::vector<int64_t>{16, 16, 4}));
  EXPECT_EQ(s.target[0][0][0].item<int>(), 1);  // floor
  // Without motion compensation the first point is placed like the second.
  lo.motion_compensation = false;
  FrameLoader l2(d, {"clip_0"}, lo);
  EXPECT_NEAR(l2.lidar_points(0, 1)[0][0].item<float>(), expect1[0], 1e-4);
  models::FrameBatch b = l.collate({s, s}, {true, false});
  EXPECT_EQ(b.images.size(0), 2);
  EXPECT_EQ(b.sequence_start[0].item<bool>(), true);
  EXPECT_EQ(b.sequence_start[1].item<bool>(), false);
}

// Returns from the robot's own body (label 254, docs/FORMAT.md) are not scene points: the loader
// gives them to no network input and no point-label loss.
TEST(Loader, DropsReturnsFromTheRobotsOwnBody) {
  TinySet t("loader_body", 1, 2);
  LidarSweep sw;
  sw.push_back(Eigen::Vector3f(1.0f, 0.5f, -0.3f), 0.5f, 0, 0.0f, 5, 0);
  sw.push_back(Eigen::Vector3f(0.0f, 0.22f, -0.29f), 0.5f, 0, 0.0f, kEgoBodyLabel, 0);
  sw.push_back(Eigen::Vector3f(2.0f, -0.5f, -0.3f), 0.5f, 1, 0.0f, 6, 0);
  write_pcd(t.root / "clip_0" / "000001" / "lidar.pcd", sw);
  LoaderOptions lo;
  lo.image_size = {64, 48};
  lo.output_stride = 2;
  lo.label_mask = "none";
  const Dataset d = Dataset::open(t.root);
  FrameLoader l(d, {"clip_0"}, lo);
  torch::Tensor labels;
  const torch::Tensor pts = l.lidar_points(0, 1, &labels);
  ASSERT_EQ(pts.size(0), 2);
  ASSERT_EQ(labels.size(0), 2);
  EXPECT_EQ(labels[0].item<int>(), 5);
  EXPECT_EQ(labels[1].item<int>(), 6);
  EXPECT_NEAR(pts[1][0].item<float>(), 2.0f, 1e-4);
}

// image_input: undistorted: the loader remaps each raw image to its pinhole camera before the
// resize, exactly as models::ImageUndistorter does; raw images otherwise.
TEST(Loader, UndistortsImagesWhenTheModelAsksForIt) {
  TinySet t("undistort", 1, 1);
  const Dataset d = Dataset::open(t.root);
  LoaderOptions lo;
  lo.image_size = {64, 48};
  lo.label_mask = "none";
  lo.need_labels = false;
  FrameLoader raw(d, {"clip_0"}, lo);
  lo.undistort_images = true;
  FrameLoader und(d, {"clip_0"}, lo);
  const torch::Tensor a = raw.load(0, 0).images, b = und.load(0, 0).images;
  for (size_t i = 0; i < d.rig().cameras.size(); ++i) {
    const auto& cam = d.rig().cameras[i];
    const cv::Mat img = d.read_image("clip_0", d.clip("clip_0").frames[0].id, cam.name);
    const torch::Tensor want = models::image_to_tensor(models::ImageUndistorter(cam.model).apply(img), 64, 48);
    EXPECT_TRUE(torch::equal(b[int64_t(i)], want)) << cam.name;
    EXPECT_TRUE(torch::equal(a[int64_t(i)], models::image_to_tensor(img, 64, 48))) << cam.name;
    EXPECT_FALSE(torch::equal(a[int64_t(i)], b[int64_t(i)])) << cam.name << ": the remap changed nothing";
  }
  // The model tells the runner.
  models::ModelContext ctx{d.grid(), d.classes().num_ids(), d.classes().free_id, d.classes().ignore_id};
  std::string cfg = read_file(kConfigs / "models" / "humanoidocc_small.yaml");
  EXPECT_FALSE(models::create_model(ConfigNode::parse(cfg, "m"), ctx)->undistorted_input());
  cfg.replace(cfg.find("projection: distortion_aware"), 28, "projection: pinhole");
  cfg.replace(cfg.find("image_input: raw"), 16, "image_input: undistorted");
  EXPECT_TRUE(models::create_model(ConfigNode::parse(cfg, "m"), ctx)->undistorted_input());
}

TEST(Loader, LabelsFromLogitsEqualUpsampleThenArgmax) {
  torch::manual_seed(5);
  torch::Tensor l = torch::randn({2, 5, 3, 4, 2});
  l.select(1, 3).select(1, 0).fill_(10);  // ties between classes 3 and 4 at x = 0
  l.select(1, 4).select(1, 0).fill_(10);
  for (int64_t s : {1, 2, 3}) {
    const torch::Tensor ref = (s == 1 ? l : models::upsample_logits(l, s)).argmax(1).to(torch::kUInt8);
    EXPECT_TRUE(torch::equal(labels_from_logits(l, s), ref)) << s;
  }
}

// ------------------------------------------------------------------ end to end

double miou_against(const TinySet& t, const fs::path& pred, const std::string& clip, int frames, int first_label) {
  const Dataset d = Dataset::open(t.root);
  std::vector<double> inter(4, 0), uni(4, 0);
  for (int f = 0; f < frames; ++f) {
    char id[16];
    std::snprintf(id, sizeof id, "%06d", f);
    const OccupancyFrame p = read_occupancy(pred / clip / id / "labels.npz", d.grid().dims, false);
    const OccupancyFrame& g = t.labels[size_t(first_label + f)];
    for (size_t i = 0; i < g.size(); ++i)
      for (int k = 1; k < 4; ++k) {
        inter[size_t(k)] += (p.semantics[i] == k) && (g.semantics[i] == k);
        uni[size_t(k)] += (p.semantics[i] == k) || (g.semantics[i] == k);
      }
  }
  double m = 0;
  for (int k = 1; k < 4; ++k) m += inter[size_t(k)] / std::max(1.0, uni[size_t(k)]) / 3;
  return m;
}

TEST(Train, OverfitsTwoFramesThenPredictsThemForEval) {
  TinySet t("overfit", 1, 2);
  const fs::path dir = temp_dir("overfit_run");
  const fs::path cfg = write_config(
      dir, tiny_config("  lr: 0.01\n  weight_decay: 0.0001\n  epochs: 60\n  warmup_steps: 5\n  grad_clip: 10\n"
                       "  label_mask: none\n  history_from_epoch: 2\n  checkpoint_every: 1000\n"));
  TrainOptions o;
  o.config = cfg;
  o.data = t.root;
  o.out = dir / "run";
  o.quiet = true;
  const TrainResult r = train(o);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.steps_done, 120);
  EXPECT_LT(r.final_loss, 0.35 * r.first_loss) << r.first_loss << " -> " << r.final_loss;
  for (const char* f : {"config.yaml", "checkpoint.pt", "model.pt", "loss.csv", "train.json"})
    EXPECT_TRUE(fs::exists(o.out / f)) << f;
  const auto rows = read_csv(o.out / "loss.csv");
  ASSERT_EQ(rows.size(), 121u);
  EXPECT_EQ(rows[0][0], "step");
  ASSERT_EQ(rows[0].size(), 10u);
  EXPECT_EQ(rows[0][8], "aux");
  EXPECT_EQ(rows[120][0], "120");
  EXPECT_EQ(rows[120][1], "60");
  const auto summary = nlohmann::json::parse(read_file(o.out / "train.json"));
  EXPECT_EQ(summary.at("steps").get<int>(), 120);
  EXPECT_GT(summary.at("params").get<int64_t>(), 1000);
  EXPECT_EQ(summary.at("config_text").get<std::string>(), read_file(cfg));
  // Predict the same frames (split train) with history; mIoU over the three occupied classes.
  PredictOptions p;
  p.run = o.out;
  p.data = t.root;
  p.split = "train";
  p.out = dir / "pred";
  p.quiet = true;
  const PredictResult pr = predict(p);
  EXPECT_EQ(pr.frames, 2);
  EXPECT_GT(pr.median_ms, 0.0);
  const double miou = miou_against(t, p.out, "clip_0", 2, 0);
  EXPECT_GT(miou, 0.5) << "mIoU on the training frames";
  const auto pj = nlohmann::json::parse(read_file(p.out / "predict.json"));
  EXPECT_EQ(pj.at("frames").get<int>(), 2);
  fs::remove_all(dir);
}

TEST(Train, EvaluatesTheValSplitDuringTraining) {
  TinySet t("evalevery", 2, 3);
  const fs::path dir = temp_dir("evalevery_run");
  fs::create_directories(dir);
  write_file_atomically(
      dir / "metric.yaml",
      "preset: tiny\ngrid: {range_m: [-1.6, -1.6, -0.4, 1.6, 1.6, 0.4], voxel_m: 0.1}\nclasses: home\n"
      "mask: camera\nnan_rule: cvpr2023\nrays: {enabled: false}\n");
  const fs::path cfg = write_config(
      dir, tiny_config("  lr: 0.01\n  epochs: 2\n  warmup_steps: 2\n  label_mask: none\n  checkpoint_every: 1000\n"
                       "  eval_every: 4\n  eval_frames_per_clip: 2\n  eval_preset: " +
                       (dir / "metric.yaml").string() + "\n"));
  TrainOptions o;
  o.config = cfg;
  o.data = t.root;
  o.out = dir / "run";
  o.quiet = true;
  ASSERT_TRUE(train(o).finished);  // 2 epochs x 6 frames: evaluations at steps 4, 8, 12
  const auto rows = read_csv(o.out / "metrics.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0][0], "step");
  EXPECT_EQ(rows[1][0], "4");
  EXPECT_EQ(rows[3][0], "12");
  EXPECT_EQ(rows[3][4], "2");  // frames: the first 2 of the one val clip
  const auto summary = nlohmann::json::parse(read_file(o.out / "train.json"));
  const auto& pts = summary.at("eval").at("points");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[2].at("step").get<int>(), 12);
  EXPECT_GE(pts[2].at("geometric_IoU").get<double>(), 0.0);
  EXPECT_LE(pts[2].at("geometric_IoU").get<double>(), 1.0);
  EXPECT_TRUE(pts[2].at("RayIoU").is_null());  // rays off in this metric config
  fs::remove_all(dir);
}

TEST(Train, ReferencePredictorsFitWithoutGradientSteps) {
  TinySet t("reference", 2, 2);
  const fs::path dir = temp_dir("reference_run");
  const fs::path cfg = write_config(dir, "model: lidar_sweep\nnetwork: {}\ntrain: {label_mask: none}\n");
  TrainOptions o;
  o.config = cfg;
  o.data = t.root;
  o.out = dir / "run";
  o.quiet = true;
  ASSERT_TRUE(train(o).finished);
  const auto summary = nlohmann::json::parse(read_file(o.out / "train.json"));
  EXPECT_FALSE(summary.at("learned").get<bool>());
  EXPECT_EQ(summary.at("steps").get<int>(), 0);
  PredictOptions p;
  p.run = o.out;
  p.data = t.root;
  p.split = "train";
  p.out = dir / "pred";
  p.quiet = true;
  predict(p);
  // The sweep's points lie in the occupied voxels: every occupied voxel is hit (2 points each,
  // most of them), and the layer classes are right: floor layers 1, the box's layers its class.
  const double miou = miou_against(t, p.out, "clip_0", 2, 0);
  EXPECT_GT(miou, 0.3) << "mIoU of the sweep reference on its own frames";
  fs::remove_all(dir);
}

std::vector<torch::Tensor> weights_of(const fs::path& run, const fs::path& data) {
  const Dataset ds = Dataset::open(data);
  models::ModelContext ctx{ds.grid(), ds.classes().num_ids(), ds.classes().free_id, ds.classes().ignore_id};
  auto m = load_run_model(run, ctx, RunWeights::kModel).model;
  std::vector<torch::Tensor> w;
  for (const auto& p : m->named_parameters()) w.push_back(p.value().clone());
  for (const auto& b : m->named_buffers()) w.push_back(b.value().clone());
  return w;
}

TEST(Train, ResumeGivesTheSameWeightsAsAnUninterruptedRun) {
  TinySet t("resume", 2, 3);
  const fs::path dir = temp_dir("resume_run");
  // 3 epochs x 6 steps; temporal fusion from epoch 2; dropout on (RNG state must be restored);
  // the weight average on (it is checkpointed too).
  const fs::path cfg =
      write_config(dir, tiny_config("  lr: 0.005\n  epochs: 3\n  warmup_steps: 3\n  grad_clip: 5\n  label_mask: none\n"
                                    "  history_from_epoch: 2\n  checkpoint_every: 4\n  ema_decay: 0.9\n",
                                    0.1));
  TrainOptions a;
  a.config = cfg;
  a.data = t.root;
  a.out = dir / "a";
  a.quiet = true;
  ASSERT_TRUE(train(a).finished);
  TrainOptions b = a;
  b.out = dir / "b";
  b.stop_after_step = 4;  // epoch 1 (history off), mid-clip
  TrainResult rb = train(b);
  EXPECT_FALSE(rb.finished);
  EXPECT_EQ(rb.steps_done, 4);
  EXPECT_FALSE(fs::exists(b.out / "model.pt"));
  b.resume = true;
  b.stop_after_step = 9;  // epoch 2 (history on), at a clip boundary
  rb = train(b);
  EXPECT_EQ(rb.steps_done, 9);
  b.stop_after_step = 0;
  rb = train(b);
  EXPECT_TRUE(rb.finished);
  EXPECT_EQ(rb.steps_done, 18);
  const auto wa = weights_of(a.out, t.root), wb = weights_of(b.out, t.root);
  ASSERT_EQ(wa.size(), wb.size());
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i])) << "tensor " << i;
  // The loss log of the resumed run is the uninterrupted one (same steps, same losses).
  const auto ra = read_csv(a.out / "loss.csv"), rb_rows = read_csv(b.out / "loss.csv");
  ASSERT_EQ(ra.size(), rb_rows.size());
  for (size_t i = 1; i < ra.size(); ++i) EXPECT_EQ(ra[i][3], rb_rows[i][3]) << "row " << i;
  // Another dataset whose clip names and frame counts match (here: another name) is not resumed on.
  TrainOptions c = a;
  c.out = dir / "c";
  c.stop_after_step = 2;
  train(c);
  fs::copy(t.root, dir / "other_data", fs::copy_options::recursive);
  std::string yaml = read_file(dir / "other_data" / "dataset.yaml");
  yaml.replace(yaml.find("name: tiny_runner"), 17, "name: tiny_other_");
  write_file_atomically(dir / "other_data" / "dataset.yaml", yaml);
  c.data = dir / "other_data";
  c.resume = true;
  const std::string other = error_of([&] { train(c); });
  EXPECT_NE(other.find("was written for another dataset"), std::string::npos) << other;
  // Resuming a finished run (hocc run after a kill between model.pt and its marker) changes
  // nothing; a changed config is refused.
  EXPECT_TRUE(train(b).finished);
  const auto wb2 = weights_of(b.out, t.root);
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb2[i])) << "tensor " << i;
  EXPECT_EQ(nlohmann::json::parse(read_file(b.out / "train.json"))["steps"], 18);
  const fs::path cfg2 = write_config(dir / "other", tiny_config("  lr: 0.004\n  epochs: 3\n  label_mask: none\n"));
  b.config = cfg2;
  EXPECT_NE(error_of([&] { train(b); }).find("differs from"), std::string::npos);
  fs::remove_all(dir);
}

// A run started from another (train.init_from) with its image branch frozen (train.freeze) ends
// with that branch's weights and BatchNorm statistics exactly the source's, and trains the rest.
TEST(Train, InitFromWithFrozenBlocksKeepsThemAsTheSourceHadThem) {
  TinySet t("init_freeze", 2, 3);
  const fs::path dir = temp_dir("init_freeze_run");
  TrainOptions a;
  a.config = write_config(dir / "a", tiny_config("  lr: 0.01\n  epochs: 2\n  warmup_steps: 2\n  label_mask: none\n"));
  a.data = t.root;
  a.out = dir / "a" / "run";
  a.quiet = true;
  ASSERT_TRUE(train(a).finished);
  TrainOptions b = a;
  b.config = write_config(dir / "b", tiny_config("  lr: 0.01\n  epochs: 2\n  warmup_steps: 2\n  label_mask: none\n"
                                                 "  init_from: " +
                                                 a.out.string() + "\n  freeze: [image_backbone, image_neck]\n"));
  b.out = dir / "b" / "run";
  ASSERT_TRUE(train(b).finished);
  const Dataset ds = Dataset::open(t.root);
  models::ModelContext ctx{ds.grid(), ds.classes().num_ids(), ds.classes().free_id, ds.classes().ignore_id};
  auto ma = load_run_model(a.out, ctx, RunWeights::kModel).model,
       mb = load_run_model(b.out, ctx, RunWeights::kModel).model;
  std::map<std::string, torch::Tensor> wa;
  for (const auto& p : ma->named_parameters()) wa[p.key()] = p.value();
  for (const auto& p : ma->named_buffers()) wa[p.key()] = p.value();
  int frozen = 0, moved = 0;
  auto check = [&](const std::string& name, const torch::Tensor& v) {
    const bool image = name.rfind("image_backbone.", 0) == 0 || name.rfind("image_neck.", 0) == 0;
    if (image) {
      EXPECT_TRUE(torch::equal(v, wa.at(name))) << name;
      ++frozen;
    } else if (v.is_floating_point() && !torch::equal(v, wa.at(name))) {
      ++moved;
    }
  };
  for (const auto& p : mb->named_parameters()) check(p.key(), p.value());
  for (const auto& p : mb->named_buffers()) check(p.key(), p.value());
  EXPECT_GT(frozen, 10);
  EXPECT_GT(moved, 10) << "the blocks that are not frozen train on";
  const auto info = nlohmann::json::parse(read_file(b.out / "train.json"));
  EXPECT_EQ(info["init_from"]["tensors_copied"], info["init_from"]["tensors"]) << info["init_from"].dump();
  EXPECT_EQ(info["freeze"].size(), 2u);
  fs::remove_all(dir);
}

// SIGINT stops after the current step with a checkpoint (exit status 130 from the CLI);
// --resume then ends where an uninterrupted run ends.
TEST(Train, SigintCheckpointsAndResumes) {
  TinySet t("sigint", 2, 3);
  const fs::path dir = temp_dir("sigint_run");
  const fs::path cfg = write_config(
      dir, tiny_config("  lr: 0.005\n  epochs: 4\n  warmup_steps: 3\n  label_mask: none\n  history_from_epoch: 99\n"
                       "  checkpoint_every: 1000\n",
                       0.1));
  TrainOptions a{cfg, t.root, dir / "a", false, 0, "train", true};
  ASSERT_TRUE(train(a).finished);
  TrainOptions b{cfg, t.root, dir / "b", false, 0, "train", true};
  std::thread killer([&] {
    for (int i = 0; i < 2000; ++i) {  // wait for three logged steps
      if (fs::exists(b.out / "loss.csv") && read_csv(b.out / "loss.csv").size() >= 4) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(::getpid(), SIGINT);
  });
  TrainResult r = train(b);
  killer.join();
  ASSERT_EQ(r.interrupted_by, SIGINT);
  EXPECT_FALSE(r.finished);
  EXPECT_GE(r.steps_done, 3);
  EXPECT_LT(r.steps_done, 24);
  EXPECT_TRUE(fs::exists(b.out / "checkpoint.pt"));
  b.resume = true;
  r = train(b);
  EXPECT_TRUE(r.finished);
  const auto wa = weights_of(a.out, t.root), wb = weights_of(b.out, t.root);
  ASSERT_EQ(wa.size(), wb.size());
  for (size_t i = 0; i < wa.size(); ++i) ASSERT_TRUE(torch::equal(wa[i], wb[i])) << "tensor " << i;
  fs::remove_all(dir);
}

// ------------------------------------------------------------------ TorchScript

// A TorchScript network written from C++ with the contract of docs/TRAINING.md: it predicts
// class 1 below z index 2 (floor) and free above, whatever the input; it checks the shapes.
void write_script(const fs::path& path, int K, int X, int Y, int Z) {
  torch::jit::Module m("FloorNet");
  m.define(R"(
def forward(self, images, points, T_ego_from_cam, T_world_from_ego, sequence_start):
    assert images.dim() == 5 and images.size(2) == 3
    assert points.dim() == 2 and points.size(1) == 4
    assert T_ego_from_cam.is_floating_point() and T_ego_from_cam.size(1) == images.size(1)
    assert T_world_from_ego.dim() == 3 and sequence_start.dim() == 1
    logits = torch.zeros([1, )" +
           std::to_string(K) + ", " + std::to_string(X) + ", " + std::to_string(Y) + ", " + std::to_string(Z) + R"(])
    logits[:, 0, :, :, :] = 1.0
    logits[:, 1, :, :, 0] = 2.0
    return logits
)");
  m.save(path.string());
}

TEST(Predict, TorchScriptModuleStandsInForTheNetwork) {
  TinySet t("script", 1, 2);
  const fs::path dir = temp_dir("script_run");
  const fs::path cfg = write_config(dir, tiny_config("  epochs: 1\n  label_mask: none\n"));
  TrainOptions o;
  o.config = cfg;
  o.data = t.root;
  o.out = dir / "run";
  o.quiet = true;
  o.stop_after_step = 1;
  train(o);  // a run folder (config.yaml); the weights are not used
  write_script(dir / "floor.pt", 14, 16, 16, 4);
  PredictOptions p;
  p.run = o.out;
  p.data = t.root;
  p.split = "val";
  p.out = dir / "pred";
  p.torchscript = dir / "floor.pt";
  p.quiet = true;
  EXPECT_EQ(predict(p).frames, 2);
  const OccupancyFrame f = read_occupancy(p.out / "clip_0" / "000001" / "labels.npz", t.grid.dims, false);
  const GridSpec& g = t.grid;
  EXPECT_EQ(f.semantics[g.flat(5, 7, 0)], 1);  // coarse z 0 -> fine z 0, 1
  EXPECT_EQ(f.semantics[g.flat(5, 7, 1)], 1);
  EXPECT_EQ(f.semantics[g.flat(5, 7, 2)], 0);
  EXPECT_NE(
      nlohmann::json::parse(read_file(p.out / "predict.json")).at("weights").get<std::string>().find("torchscript"),
      std::string::npos);
  // Wrong output layout: an error naming the module; the old predictions stay untouched.
  write_script(dir / "bad.pt", 14, 15, 16, 4);
  p.torchscript = dir / "bad.pt";
  EXPECT_NE(error_of([&] { predict(p); }).find("bad.pt"), std::string::npos);
  EXPECT_TRUE(fs::exists(p.out / "clip_0" / "000001" / "labels.npz"));
  write_file_atomically(dir / "junk.pt", "not a module");
  p.torchscript = dir / "junk.pt";
  EXPECT_NE(error_of([&] { predict(p); }).find("junk.pt"), std::string::npos);
  fs::remove_all(dir);
}

// The same contract with a module exported by Debian's python3-torch (skipped when absent).
TEST(Predict, TorchScriptFromPyTorch) {
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 has no torch (apt-get install python3-torch)";
  TinySet t("pyscript", 1, 2);
  const fs::path dir = temp_dir("pyscript_run");
  const fs::path cfg = write_config(dir, tiny_config("  epochs: 1\n  label_mask: none\n"));
  TrainOptions o{cfg, t.root, dir / "run", false, 1, "train", true};
  train(o);
  const fs::path py = dir / "export.py";
  write_file_atomically(py, R"(import sys, torch
class FloorNet(torch.nn.Module):
    def forward(self, images: torch.Tensor, points: torch.Tensor, T_ego_from_cam: torch.Tensor,
                T_world_from_ego: torch.Tensor, sequence_start: torch.Tensor) -> torch.Tensor:
        logits = torch.zeros([1, 14, 16, 16, 4])
        logits[:, 0] = 1.0
        logits[:, 1, :, :, 0] = 2.0
        return logits
torch.jit.script(FloorNet()).save(sys.argv[1])
)");
  ASSERT_EQ(std::system(("/usr/bin/python3 " + py.string() + " " + (dir / "net.pt").string()).c_str()), 0);
  PredictOptions p{o.out, t.root, "val", dir / "pred", dir / "net.pt", true};
  EXPECT_EQ(predict(p).frames, 2);
  EXPECT_EQ(
      read_occupancy(p.out / "clip_0" / "000000" / "labels.npz", t.grid.dims, false).semantics[t.grid.flat(1, 1, 0)],
      1);
  fs::remove_all(dir);
}

// ------------------------------------------------------------------ bad input

TEST(Errors, BadInputNamesFileKeyOrFrame) {
  TinySet t("errors", 1, 2, /*write_labels=*/false);
  const fs::path dir = temp_dir("errors_run");
  const fs::path cfg = write_config(dir, tiny_config("  epochs: 1\n  label_mask: none\n"));
  TrainOptions o{cfg, t.root, dir / "run", false, 0, "train", true};
  // No labels yet.
  std::string e = error_of([&] { train(o); });
  EXPECT_NE(e.find("labels.npz"), std::string::npos) << e;
  EXPECT_NE(e.find("clip_0"), std::string::npos) << e;
  for (size_t i = 0; i < t.labels.size(); ++i) {
    OccupancyFrame occ = t.labels[i];
    occ.mask_camera.clear();
    char id[16];
    std::snprintf(id, sizeof id, "%06d", int(i));
    write_occupancy(t.root / "clip_0" / id / "labels.npz", occ);
  }
  // Unknown train key, unknown root key, missing config, unknown split.
  o.config = write_config(dir / "k", tiny_config("  epochs: 1\n  learning_rate: 0.1\n"));
  EXPECT_NE(error_of([&] { train(o); }).find("train.learning_rate"), std::string::npos);
  o.config = write_config(dir / "r", tiny_config("  epochs: 1\n") + "optimizer: sgd\n");
  EXPECT_NE(error_of([&] { train(o); }).find("optimizer"), std::string::npos);
  o.config = dir / "missing.yaml";
  EXPECT_NE(error_of([&] { train(o); }).find("missing.yaml"), std::string::npos);
  o.config = cfg;
  o.split = "nosuch";
  EXPECT_NE(error_of([&] { train(o); }).find("nosuch"), std::string::npos);
  o.split = "train";
  // label_mask camera without mask_camera in the labels.
  o.config = write_config(dir / "m", tiny_config("  epochs: 1\n  label_mask: camera\n"));
  e = error_of([&] { train(o); });
  EXPECT_NE(e.find("mask_camera"), std::string::npos) << e;
  EXPECT_NE(e.find("labels.npz"), std::string::npos) << e;
  for (size_t i = 0; i < t.labels.size(); ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "%06d", int(i));
    write_occupancy(t.root / "clip_0" / id / "labels.npz", t.labels[i]);
  }
  // Resume without a checkpoint; an existing run without --resume.
  o.config = cfg;
  o.out = dir / "fresh";
  o.resume = true;
  EXPECT_NE(error_of([&] { train(o); }).find("checkpoint"), std::string::npos);
  o.resume = false;
  o.stop_after_step = 1;
  train(o);
  EXPECT_NE(error_of([&] { train(o); }).find("--resume"), std::string::npos);
  // train.init_from that is not a finished run: its key named, no RUN_DIR left behind.
  o.config = write_config(
      dir / "i", tiny_config("  epochs: 1\n  label_mask: none\n  init_from: " + (dir / "nosuch_run").string() + "\n"));
  o.out = dir / "init";
  e = error_of([&] { train(o); });
  EXPECT_NE(e.find("train.init_from"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.out));
  // train.freeze naming a block the model does not have.
  o.config = write_config(dir / "z", tiny_config("  epochs: 1\n  label_mask: none\n  freeze: [image_trunk]\n"));
  e = error_of([&] { train(o); });
  EXPECT_NE(e.find("train.freeze"), std::string::npos) << e;
  EXPECT_NE(e.find("image_trunk"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.out));
  // Predict from a folder that is not a run.
  PredictOptions p{dir, t.root, "val", dir / "pred", "", true};
  EXPECT_NE(error_of([&] { predict(p); }).find("config.yaml"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "pred"));
  fs::remove_all(dir);
}

// The CLI: exit status 2 and one line naming the problem (when the hocc binary is built).
TEST(Errors, CliExitStatusTwoOnBadInput) {
  const fs::path exe = fs::path(hocc::test::binary_dir()) / "bin" / "hocc";
  if (!fs::exists(exe)) GTEST_SKIP() << exe << " not built";
  auto run = [&](const std::string& args) {
    const int st = std::system((exe.string() + " " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  EXPECT_EQ(run("train --config /nonexistent.yaml --data /nonexistent --out /tmp/x"), 2);
  EXPECT_EQ(run("predict --run /nonexistent --data /nonexistent --out /tmp/x"), 2);
  EXPECT_EQ(run("model-info --config /nonexistent.yaml"), 2);
  EXPECT_EQ(run("train --config a.yaml"), 2);  // missing options
  EXPECT_EQ(run("model-info --config " + (kConfigs / "models" / "humanoidocc_small.yaml").string()), 0);
}

}  // namespace
}  // namespace hocc::runner
