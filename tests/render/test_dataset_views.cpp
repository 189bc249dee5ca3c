// Views of a dataset frame (built when hocc_data exists): a small dataset written with
// DatasetWriter, a LiDAR wall in front of the robot, and checks of where its points land.
#ifdef HOCC_RENDER_HAS_DATA
#include <gtest/gtest.h>

#include <unistd.h>

#include <random>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/dataset.h"
#include "render/dataset_views.h"
#include "render/report.h"

namespace fs = std::filesystem;

namespace hocc::render {
namespace {

struct SmallDataset {
  fs::path root;
  std::vector<Eigen::Vector3f> wall_ego;  // LiDAR points, ego frame
  SmallDataset() {
    root = fs::temp_directory_path() /
           ("hocc_views_" + std::to_string(::getpid()) + "_" + std::to_string(std::random_device{}()));
    Rig rig = Rig::load(config_dir() / "rig" / "humanoid_head.yaml");
    for (auto& c : rig.cameras) c.model = c.model.scaled(0.25);
    DatasetMeta meta;
    meta.name = "views_test";
    meta.scene_type = "home";
    meta.clips = {"c0"};
    meta.splits = {{"val", {"c0"}}};
    const GridSpec grid = GridSpec::humanoid();
    DatasetWriter w(root, meta, config_dir() / "classes" / "home.yaml", grid, rig);
    ClipInfo clip;
    clip.name = "c0";
    clip.scene = "test";
    for (int f = 0; f < 2; ++f) {
      FrameInfo fi;
      fi.id = "00000" + std::to_string(f);
      fi.timestamp_s = 0.1 * f;
      clip.frames.push_back(fi);
    }
    w.write_clip(clip);
    // A wall 3 m ahead, 4 m wide, from the floor to head height, as LiDAR points.
    LidarSweep sweep;
    const Transform T_lidar_from_ego = rig.lidar.T_ego_from_lidar.inverse();
    for (int a = 0; a <= 80; ++a)
      for (int b = 0; b <= 30; ++b) {
        const Eigen::Vector3f p(3.0f, -2.0f + 0.05f * a, -1.4f + 0.05f * b);
        wall_ego.push_back(p);
        sweep.push_back((T_lidar_from_ego.cast<float>() * p), 0.5f, uint16_t(b), 0.f, 10, 0);
      }
    for (const auto& fi : clip.frames) {
      w.write_lidar("c0", fi.id, sweep);
      w.write_boxes("c0", fi.id, {});
      for (const auto& c : rig.cameras)
        w.write_image("c0", fi.id, c.name, cv::Mat(c.model.height, c.model.width, CV_8UC3, cv::Scalar(128, 128, 128)));
      OccupancyFrame occ = OccupancyFrame::empty(grid, 0);
      for (int j = 80; j < 120; ++j)
        for (int k = 0; k < 15; ++k) occ.semantics[grid.flat(130, j, k)] = 10;
      occ.mask_camera.assign(grid.num_voxels(), 1);
      write_occupancy(root / "c0" / fi.id / "labels.npz", occ);
    }
  }
  ~SmallDataset() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};

TEST(DatasetViews, AllViewsAndLidarLandsOnTheWallInTheFrontImage) {
  SmallDataset sd;
  const Dataset ds = Dataset::open(sd.root);
  Renderer r;
  FrameViewOptions o;
  o.render.width = 320;
  o.render.height = 180;
  o.tile_width = 240;
  OccupancyFrame pred = ds.read_labels("c0", "000000");
  for (int j = 80; j < 100; ++j) pred.semantics[ds.grid().flat(130, j, 3)] = 4;  // wrong class on part of the wall
  const auto views = frame_views(r, ds, "c0", "000000", &pred, o);
  std::vector<std::string> names;
  for (const auto& v : views) names.push_back(v.name);
  EXPECT_EQ(names, (std::vector<std::string>{"occupancy", "comparison", "lidar_perspective", "lidar_bev", "mosaic",
                                             "panorama", "lidar_in_images"}));
  for (const auto& v : views) EXPECT_FALSE(v.image.empty()) << v.name;
  EXPECT_NE(views[1].caption.find("wrong class 20"), std::string::npos) << views[1].caption;
  // The front camera: the one whose optical axis points most along ego +x.
  const Rig& rig = ds.rig();
  size_t front = 0;
  for (size_t n = 0; n < rig.cameras.size(); ++n)
    if (rig.cameras[n].T_ego_from_cam.linear().col(2).x() > rig.cameras[front].T_ego_from_cam.linear().col(2).x())
      front = n;
  const CameraSensor& cam = rig.cameras[front];
  const Eigen::Vector3d centre = (cam.T_ego_from_cam.inverse() * Eigen::Vector3d(3.0, 0.0, -0.7));
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.model.project(centre, &uv));
  const cv::Mat& mosaic = views[6].image;
  const int tile_h = int(std::lround(double(cam.model.height) * 240 / cam.model.width));
  const double s = 240.0 / cam.model.width;
  const int x = int(front % 3) * 240 + int(std::lround((uv.x() + 0.5) * s - 0.5));
  const int y = int(front / 3) * tile_h + int(std::lround((uv.y() + 0.5) * s - 0.5));
  // Around the wall's centre the grey image is covered by coloured points.
  int coloured = 0;
  for (int dy = -4; dy <= 4; ++dy)
    for (int dx = -4; dx <= 4; ++dx) {
      const cv::Vec3b p = mosaic.at<cv::Vec3b>(y + dy, x + dx);
      coloured += !(p[0] == 128 && p[1] == 128 && p[2] == 128);
    }
  EXPECT_GT(coloured, 20);
  // The plain mosaic there is the grey image.
  EXPECT_EQ(views[4].image.at<cv::Vec3b>(y, x), cv::Vec3b(128, 128, 128));
  EXPECT_THROW(frame_views(r, ds, "c0", "999999", nullptr, o), InputError);
}

TEST(DatasetViews, ReportWithDatasetSummaryAndGallery) {
  SmallDataset sd;
  const fs::path dir = sd.root.parent_path() / (sd.root.filename().string() + "_rep");
  fs::create_directories(dir / "pred" / "c0");
  const Dataset ds = Dataset::open(sd.root);
  for (const char* f : {"000000", "000001"})
    write_occupancy(dir / "pred" / "c0" / (std::string(f) + ".npz"), ds.read_labels("c0", f));
  nlohmann::json result = {{"mIoU", 0.5}, {"RayIoU", 0.4}};
  write_file_atomically(dir / "RESULT.json", result.dump());
  nlohmann::json m = {{"runs", {{{"name", "perfect"}, {"result", "RESULT.json"}, {"predictions", "pred"}}}},
                      {"dataset", {{"path", sd.root.string()}, {"split", "val"}}},
                      {"gallery", {{"run", "perfect"}, {"max_frames", 2}}}};
  write_file_atomically(dir / "m.json", m.dump());
  const auto s = write_report({dir / "m.json", dir / "out", false, 320, 180});
  EXPECT_GE(s.images, 14u);  // 2 frames x 7 views + the clip animation
  EXPECT_TRUE(fs::exists(dir / "out" / "img" / "c0_000001_comparison.png"));
  EXPECT_TRUE(fs::exists(dir / "out" / "img" / "c0_sequence.webp"));
  const std::string freq = read_file(dir / "out" / "tables" / "class_frequencies.csv");
  EXPECT_NE(freq.find("appliance,1200,100.00"), std::string::npos) << freq;  // id 10: 40 x 15 voxels x 2 frames
  const std::string dst = read_file(dir / "out" / "tables" / "dataset.csv");
  EXPECT_NE(dst.find("val,1,2,2"), std::string::npos) << dst;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace hocc::render
#endif
