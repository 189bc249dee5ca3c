#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "data/dataset.h"
#include "common/test_util.h"
#include "common/paths.h"

namespace fs = std::filesystem;
using namespace hocc;

namespace {

const fs::path kConfigs = fs::path(hocc::test::source_dir()) / "configs";

// A small dataset: 2 clips x 3 frames, the humanoid rig scaled to 1/8 (120 x 96 images).
struct TinyDataset {
  fs::path root;
  Rig rig;
  explicit TinyDataset(const std::string& tag) {
    root = fs::temp_directory_path() / ("hocc_ds_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(root);
    rig = Rig::load(kConfigs / "rig" / "humanoid_head.yaml");
    for (auto& c : rig.cameras) c.model = c.model.scaled(0.125);
    DatasetMeta meta;
    meta.name = "tiny";
    meta.scene_type = "home";
    meta.clips = {"clip_a", "clip_b"};
    meta.splits = {{"train", {"clip_a"}}, {"val", {"clip_b"}}};
    DatasetWriter w(root, meta, kConfigs / "classes" / "home.yaml", GridSpec::humanoid(), rig);
    for (const auto& clip : meta.clips) {
      ClipInfo c;
      c.name = clip;
      for (int f = 0; f < 3; ++f) {
        FrameInfo fi;
        fi.id = "00000" + std::to_string(f);
        fi.timestamp_s = 0.1 * f;
        fi.T_world_from_ego = make_transform_rpy({0.1 * f, 0, 1.5}, 0, 0, 0.01 * f);
        fi.T_world_from_ego_odom = make_transform_rpy({0.1 * f + 0.001, 0, 1.5}, 0, 0, 0.01 * f);
        fi.T_ego_from_rig = make_transform_rpy({0, 0, 0}, 0.01, -0.02, 0);
        c.frames.push_back(fi);
        for (const auto& cam : rig.cameras)
          w.write_image(clip, fi.id, cam.name,
                        cv::Mat(cam.model.height, cam.model.width, CV_8UC3, cv::Scalar(10, 20, 30 + f)));
        LidarSweep s;
        s.push_back({1, 2, -1}, 0.5f, 3, 0.01f, 5, 0);
        s.push_back({2, 0, 0}, 0.7f, 10, 0.02f, 1, 7);
        w.write_lidar(clip, fi.id, s);
        Box b;
        b.id = 7;
        b.class_id = 1;
        b.center_m = {2, 0, -0.6};
        b.size_m = {0.5, 0.6, 1.8};
        b.yaw_rad = 0.3;
        w.write_boxes(clip, fi.id, {b});
      }
      w.write_clip(c);
    }
  }
  ~TinyDataset() { fs::remove_all(root); }
  fs::path frame(const std::string& clip, const std::string& f) const { return root / clip / f; }
};

using test::error_of;

void replace_in_file(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = read_file(p);
  const auto pos = s.find(from);
  ASSERT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  write_file_atomically(p, s);
}

}  // namespace

TEST(Dataset, WriteThenReadBack) {
  TinyDataset t("rt");
  const Dataset d = Dataset::open(t.root);
  EXPECT_EQ(d.meta().name, "tiny");
  EXPECT_EQ(d.clips().size(), 2u);
  EXPECT_EQ(d.split("val"), std::vector<std::string>{"clip_b"});
  EXPECT_EQ(d.classes().name, "home");
  EXPECT_EQ(d.grid(), GridSpec::humanoid());
  ASSERT_EQ(d.rig().cameras.size(), 6u);
  EXPECT_NEAR(d.rig().cameras[0].model.fx, t.rig.cameras[0].model.fx, 1e-9);
  const FrameInfo& f2 = d.clip("clip_a").frames[2];
  EXPECT_NEAR(f2.T_world_from_ego.translation().x(), 0.2, 1e-12);
  EXPECT_NEAR(f2.T_world_from_ego_odom.translation().x(), 0.201, 1e-12);
  const LidarSweep s = d.read_lidar("clip_a", "000001");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.ring[1], 10);
  EXPECT_EQ(s.label[1], 1);
  EXPECT_EQ(s.instance[1], 7);
  EXPECT_FLOAT_EQ(s.time_s[0], 0.01f);
  const auto boxes = d.read_boxes("clip_b", "000002");
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_TRUE(boxes[0].contains({2.0, 0.0, -0.6}));
  EXPECT_FALSE(boxes[0].contains({2.0, 0.0, 0.5}));
  EXPECT_EQ(d.read_image("clip_a", "000000", "front").cols, 120);
  EXPECT_NO_THROW(d.validate_all(false));
  EXPECT_THROW(d.validate_all(true), InputError);  // no labels.npz yet
  OccupancyFrame o = OccupancyFrame::empty(d.grid(), 0);
  o.semantics[d.grid().flat(3, 4, 5)] = 6;
  write_occupancy(d.labels_path("clip_a", "000000"), o);
  EXPECT_EQ(d.read_labels("clip_a", "000000").semantics[d.grid().flat(3, 4, 5)], 6);
}

TEST(Dataset, ErrorsNameClipFrameFileAndField) {
  {
    TinyDataset t("nanpose");
    const fs::path cj = t.root / "clip_b" / "clip.json";
    auto j = nlohmann::json::parse(read_file(cj));
    j["frames"][1]["T_world_from_ego"][3] = nullptr;
    write_file_atomically(cj, j.dump());
    const std::string e = error_of([&] { Dataset::open(t.root); });
    EXPECT_NE(e.find("clip_b/clip.json"), std::string::npos) << e;
    EXPECT_NE(e.find("frame 000001"), std::string::npos) << e;
    EXPECT_NE(e.find("T_world_from_ego"), std::string::npos) << e;
    EXPECT_NE(e.find("NaN"), std::string::npos) << e;
  }
  {
    TinyDataset t("missing");
    fs::remove(t.frame("clip_a", "000002") / "lidar.pcd");
    const Dataset d = Dataset::open(t.root);
    const std::string e = error_of([&] { d.validate_all(false); });
    EXPECT_NE(e.find("clip_a/000002/lidar.pcd"), std::string::npos) << e;
  }
  {
    TinyDataset t("badimage");
    cv::imwrite((t.frame("clip_a", "000001") / "back.png").string(), cv::Mat(10, 10, CV_8UC3));
    const Dataset d = Dataset::open(t.root);
    const std::string e = error_of([&] { d.validate_all(false); });
    EXPECT_NE(e.find("clip_a/000001/back.png"), std::string::npos) << e;
    EXPECT_NE(e.find("rig.yaml"), std::string::npos) << e;
  }
  {
    TinyDataset t("badbox");
    replace_in_file(t.frame("clip_b", "000000") / "boxes.json", "0.5,", "0.0,");
    const Dataset d = Dataset::open(t.root);
    const std::string e = error_of([&] { d.read_boxes("clip_b", "000000"); });
    EXPECT_NE(e.find("boxes[0]"), std::string::npos) << e;
    EXPECT_NE(e.find("size_m"), std::string::npos) << e;
  }
  {
    TinyDataset t("badrig");
    replace_in_file(t.root / "rig.yaml", "width: 120", "width: -120");
    const std::string e = error_of([&] { Dataset::open(t.root); });
    EXPECT_NE(e.find("rig.yaml: cameras[0]"), std::string::npos) << e;
  }
  {  // a killed `hocc annotate` leaves its marker: the labels mix old and new, reading them fails
    TinyDataset t("annotating");
    OccupancyFrame o;
    o.dims = GridSpec::humanoid().dims;
    o.semantics.assign(size_t(o.dims[0]) * o.dims[1] * o.dims[2], 0);
    o.mask_lidar = o.mask_camera = o.semantics;
    write_occupancy(Dataset::open(t.root).labels_path("clip_a", "000000"), o);
    EXPECT_EQ(Dataset::open(t.root).read_labels("clip_a", "000000").semantics.size(), o.semantics.size());
    write_file_atomically(t.root / Dataset::kAnnotatingMarker, "hocc annotate, pid 1\n");
    const std::string e = error_of([&] { Dataset::open(t.root).validate_all(false); });
    EXPECT_NE(e.find(".annotating: the labels are incomplete"), std::string::npos) << e;
  }
  {  // names from the data are folder names: none may point outside the dataset
    TinyDataset t("escape");
    replace_in_file(t.root / "clip_b" / "clip.json", "\"000001\"", "\"../../../x\"");
    std::string e = error_of([&] { Dataset::open(t.root); });
    EXPECT_NE(e.find("clip_b/clip.json: frames[1]: 'id' '../../../x': expected 1-64 letters"), std::string::npos) << e;
    replace_in_file(t.root / "clip_b" / "clip.json", "\"../../../x\"", "\"/tmp/x\"");
    EXPECT_NE(error_of([&] { Dataset::open(t.root); }).find("'id' '/tmp/x'"), std::string::npos);
    replace_in_file(t.root / "dataset.yaml", "clip_b", "../clip_b");
    e = error_of([&] { Dataset::open(t.root); });
    EXPECT_NE(e.find("dataset.yaml: clips: clip name '../clip_b'"), std::string::npos) << e;
  }
  {
    TinyDataset t("unknownkey");
    replace_in_file(t.root / "dataset.yaml", "scene_type: home", "scene_type: home\nscene_typo: x");
    const std::string e = error_of([&] { Dataset::open(t.root); });
    EXPECT_NE(e.find("dataset.yaml: scene_typo: unknown key"), std::string::npos) << e;
  }
  {
    TinyDataset t("badlabels");
    const Dataset d = Dataset::open(t.root);
    OccupancyFrame o;
    o.dims = {200, 200, 16};
    o.semantics.assign(200 * 200 * 16, 0);
    o.mask_lidar = o.mask_camera = o.semantics;
    write_occupancy(d.labels_path("clip_a", "000000"), o);
    const std::string e = error_of([&] { d.read_labels("clip_a", "000000"); });
    EXPECT_NE(e.find("clip_a/000000/labels.npz"), std::string::npos) << e;
    EXPECT_NE(e.find("(200, 200, 16)"), std::string::npos) << e;
  }
  {
    TinyDataset t("ring");
    LidarSweep s;
    s.push_back({1, 1, 1}, 0.1f, 40, 0.0f, 5, 0);  // the rig has 40 beams: ring 40 does not exist
    write_pcd(t.frame("clip_a", "000000") / "lidar.pcd", s);
    const Dataset d = Dataset::open(t.root);
    const std::string e = error_of([&] { d.read_lidar("clip_a", "000000"); });
    EXPECT_NE(e.find("ring 40"), std::string::npos) << e;
  }
}

TEST(Dataset, ProvenanceSurvivesRewritingTheMetadata) {
  TinyDataset t("prov");
  DatasetMeta meta = Dataset::open(t.root).meta();
  meta.provenance_yaml = "seed: 42\nconfig_text: |\n  a: 1\n  b: [2, 3]\n";
  DatasetWriter::rewrite_meta(t.root, meta, GridSpec::humanoid());
  const Dataset d = Dataset::open(t.root);
  EXPECT_NE(d.meta().provenance_yaml.find("seed: 42"), std::string::npos) << d.meta().provenance_yaml;
  EXPECT_NE(d.meta().provenance_yaml.find("b: [2, 3]"), std::string::npos) << d.meta().provenance_yaml;
  DatasetWriter::rewrite_meta(t.root, d.meta(), d.grid());  // a second round trip keeps it too
  EXPECT_EQ(Dataset::open(t.root).meta().provenance_yaml, d.meta().provenance_yaml);
}

TEST(Dataset, WriterRefusesANonEmptyFolder) {
  TinyDataset t("nonempty");
  DatasetMeta meta;
  meta.name = "again";
  EXPECT_THROW(DatasetWriter(t.root, meta, kConfigs / "classes" / "home.yaml", GridSpec::humanoid(), t.rig),
               InputError);
}

TEST(Pcd, ReadsAsciiWithFewerFields) {
  const fs::path p = fs::temp_directory_path() / ("hocc_ascii_" + std::to_string(::getpid()) + ".pcd");
  write_file_atomically(p,
                        "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                        "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3 0.5\n4 5 6 0.25\n");
  const LidarSweep s = read_pcd(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_FLOAT_EQ(s.xyz_m[1].y(), 5.0f);
  EXPECT_EQ(s.label[0], 0);
  fs::remove(p);
}
