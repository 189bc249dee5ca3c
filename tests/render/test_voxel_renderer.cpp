// The OSMesa voxel renderer, checked by image content: where a voxel lands, which colour it has.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "render/voxel_renderer.h"

namespace hocc::render {
namespace {

ClassSet small_classes() {
  ClassSet cs;
  cs.name = "test";
  cs.free_id = 0;
  cs.ignore_id = 255;
  cs.classes = {{0, "free", {0, 0, 0}},
                {1, "red", {220, 30, 30}},
                {2, "green", {30, 200, 60}},
                {3, "blue", {40, 60, 230}},
                {4, "yellow", {240, 220, 20}}};
  cs.evaluated = {1, 2, 3, 4};
  return cs;
}

GridSpec small_grid() {
  return GridSpec::from_range({-4, -4, -1}, {4, 4, 1}, 0.5);  // 16 x 16 x 4
}

RenderOptions exact_options(int w = 320, int h = 240) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.lighting = false;
  o.edges = false;
  o.msaa_samples = 0;
  o.draw_bounds = false;
  o.draw_ego = false;
  o.background = {255, 255, 255};
  return o;
}

Rgb pixel_rgb(const cv::Mat& bgr, const Eigen::Vector2d& uv) {
  const cv::Vec3b p = bgr.at<cv::Vec3b>(int(std::lround(uv.y())), int(std::lround(uv.x())));
  return {p[2], p[1], p[0]};
}

Renderer& shared_renderer() {
  static Renderer r;
  return r;
}

TEST(VoxelMesh, OnlyExposedFacesMergedPerClass) {
  const GridSpec g = small_grid();
  const VoxelPalette pal = VoxelPalette::from_classes(small_classes());
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  auto faces = [&](bool merge) { return build_voxel_mesh(g, lab.data(), pal, merge).voxel_faces; };
  auto quads = [&](bool merge) { return build_voxel_mesh(g, lab.data(), pal, merge).num_quads(); };
  EXPECT_EQ(faces(true), 0u);
  lab[g.flat(3, 3, 1)] = 1;
  EXPECT_EQ(faces(true), 6u);
  EXPECT_EQ(quads(true), 6u);
  lab[g.flat(4, 3, 1)] = 2;  // neighbour along x: the shared face pair disappears
  EXPECT_EQ(faces(true), 10u);
  EXPECT_EQ(quads(true), 10u);  // different classes: nothing merges
  lab[g.flat(4, 3, 1)] = 1;
  EXPECT_EQ(quads(true), 6u);  // same class: a 2x1x1 box is 6 rectangles
  std::fill(lab.begin(), lab.end(), 0);
  for (int i = 5; i < 8; ++i)
    for (int j = 5; j < 8; ++j)
      for (int k = 0; k < 3; ++k) lab[g.flat(i, j, k)] = 3;
  EXPECT_EQ(faces(true), 54u);  // 3x3x3 block: 6 * 9 faces
  EXPECT_EQ(quads(true), 6u);
  EXPECT_EQ(quads(false), 54u);
  lab[g.flat(6, 6, 1)] = 255;  // ignore inside the block: hidden, and exposes the cavity's faces
  EXPECT_EQ(faces(true), 60u);
  EXPECT_EQ(quads(true), 12u);
  EXPECT_EQ(faces(false), 60u);
  // Every quad is counter-clockwise seen from outside (its normal agrees with its winding).
  const VoxelMesh m = build_voxel_mesh(g, lab.data(), pal);
  for (size_t q = 0; q < m.num_quads(); ++q) {
    const auto& v = m.vertices;
    const Eigen::Vector3f a(v[4 * q].x, v[4 * q].y, v[4 * q].z), b(v[4 * q + 1].x, v[4 * q + 1].y, v[4 * q + 1].z),
        c(v[4 * q + 2].x, v[4 * q + 2].y, v[4 * q + 2].z);
    const Eigen::Vector3f n(v[4 * q].nx, v[4 * q].ny, v[4 * q].nz);
    EXPECT_GT((b - a).cross(c - a).dot(n), 0.f) << "quad " << q;
  }
}

TEST(ViewCamera, BirdsEyeMapsForwardUpAndLeftLeft) {
  const GridSpec g = small_grid();
  const ViewCamera c = ViewCamera::birds_eye(g, 4.0 / 3.0);
  const auto ctr = c.project({0, 0, 0}, 320, 240);
  const auto fwd = c.project({2, 0, 0}, 320, 240);
  const auto left = c.project({0, 2, 0}, 320, 240);
  ASSERT_TRUE(ctr && fwd && left);
  EXPECT_NEAR(ctr->x(), 159.5, 1e-6);
  EXPECT_NEAR(ctr->y(), 119.5, 1e-6);
  EXPECT_LT(fwd->y(), ctr->y() - 20);  // forward is up in the image
  EXPECT_NEAR(fwd->x(), ctr->x(), 1e-6);
  EXPECT_LT(left->x(), ctr->x() - 20);  // the robot's left is image left
  EXPECT_FALSE(ViewCamera::chase(g).project({0, 0, 0}, 320, 240) == std::nullopt);
}

TEST(Renderer, ContextIsCoreProfileOnOSMesa) {
  const std::string info = shared_renderer().gl_info();
  EXPECT_NE(info.find("4.5"), std::string::npos) << info;
}

TEST(Renderer, EmptyGridRendersBackgroundOnly) {
  const GridSpec g = small_grid();
  const VoxelPalette pal = VoxelPalette::from_classes(small_classes());
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  RenderOptions o = exact_options();
  o.background = {10, 20, 30};
  const cv::Mat img = render_grid(shared_renderer(), g, lab, pal, ViewCamera::chase(g), o);
  ASSERT_EQ(img.rows, 240);
  ASSERT_EQ(img.cols, 320);
  ASSERT_EQ(img.type(), CV_8UC3);
  cv::Mat diff;
  cv::absdiff(img, cv::Scalar(30, 20, 10), diff);
  EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0);
  // With bounds and ego marker on, something is drawn.
  o.draw_bounds = o.draw_ego = true;
  const cv::Mat img2 = render_grid(shared_renderer(), g, lab, pal, ViewCamera::chase(g), o);
  cv::absdiff(img2, cv::Scalar(30, 20, 10), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 50);
}

TEST(Renderer, SingleVoxelLandsAtItsProjectedPixel) {
  const GridSpec g = small_grid();
  const VoxelPalette pal = VoxelPalette::from_classes(small_classes());
  const int i = 11, j = 4, k = 2;  // x = 1.75, y = -1.75, z = 0.25 (centre)
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  lab[g.flat(i, j, k)] = 3;
  const Eigen::Vector3d c = g.center(i, j, k);
  for (const ViewCamera& cam : {ViewCamera::birds_eye(g, 4.0 / 3.0), ViewCamera::chase(g), ViewCamera::orbit(g, 30),
                                ViewCamera::orbit(g, 200, 50)}) {
    const cv::Mat img = render_grid(shared_renderer(), g, lab, pal, cam, exact_options());
    const auto uv = cam.project(c, img.cols, img.rows);
    ASSERT_TRUE(uv);
    const Rgb got = pixel_rgb(img, *uv);
    EXPECT_EQ(got, (Rgb{40, 60, 230})) << "at " << uv->transpose();
    // The drawn pixels form one blob around the projected centre.
    cv::Mat mask;
    cv::inRange(img, cv::Scalar(230, 60, 40), cv::Scalar(230, 60, 40), mask);
    const cv::Rect box = cv::boundingRect(mask);
    EXPECT_GT(cv::countNonZero(mask), 4);
    EXPECT_TRUE(box.contains(cv::Point(int(std::lround(uv->x())), int(std::lround(uv->y())))));
    // A point 2 m away from the voxel shows the background.
    const auto far = cam.project(c + Eigen::Vector3d(-3.0, 3.0, 0), img.cols, img.rows);
    ASSERT_TRUE(far);
    EXPECT_EQ(pixel_rgb(img, *far), (Rgb{255, 255, 255}));
  }
}

TEST(Renderer, ColoursFollowThePaletteAndFreeAndIgnoreAreNotDrawn) {
  const GridSpec g = small_grid();
  const ClassSet cs = small_classes();
  const VoxelPalette pal = VoxelPalette::from_classes(cs);
  std::vector<uint8_t> lab(g.num_voxels(), 0);
  const int cells[6][4] = {{2, 2, 0, 1}, {13, 2, 1, 2}, {2, 13, 2, 3}, {13, 13, 3, 4}, {8, 8, 1, 255}, {5, 10, 3, 0}};
  for (const auto& c : cells) lab[g.flat(c[0], c[1], c[2])] = uint8_t(c[3]);
  const ViewCamera cam = ViewCamera::birds_eye(g, 4.0 / 3.0);
  const cv::Mat img = render_grid(shared_renderer(), g, lab, pal, cam, exact_options());
  for (const auto& c : cells) {
    const auto uv = cam.project(g.center(c[0], c[1], c[2]), img.cols, img.rows);
    ASSERT_TRUE(uv);
    const Rgb want = (c[3] == 0 || c[3] == 255) ? Rgb{255, 255, 255} : cs.classes[c[3]].color;
    EXPECT_EQ(pixel_rgb(img, *uv), want) << "class " << c[3];
  }
  // With lighting, a top face seen from above keeps its colour; the sides are darker.
  RenderOptions lit = exact_options();
  lit.lighting = true;
  const cv::Mat img2 = render_grid(shared_renderer(), g, lab, pal, cam, lit);
  const auto uv = cam.project(g.center(2, 2, 0), img2.cols, img2.rows);
  EXPECT_EQ(pixel_rgb(img2, *uv), cs.classes[1].color);
}

TEST(Renderer, PointsAreDrawnWhereTheyProject) {
  const GridSpec g = small_grid();
  PointLayer pts;
  pts.xyz_ego_m = {{1.0f, 2.0f, 0.0f}, {-2.5f, -1.0f, 0.5f}};
  pts.rgb = {{0, 200, 0}, {200, 0, 200}};
  pts.size_px = 5;
  RenderScene s;
  s.grid = &g;
  s.points = &pts;
  const ViewCamera cam = ViewCamera::orbit(g, 60, 40);
  const cv::Mat img = shared_renderer().render(s, cam, exact_options());
  for (size_t n = 0; n < 2; ++n) {
    const auto uv = cam.project(pts.xyz_ego_m[n].cast<double>(), img.cols, img.rows);
    ASSERT_TRUE(uv);
    EXPECT_EQ(pixel_rgb(img, *uv), pts.rgb[n]);
  }
}

}  // namespace
}  // namespace hocc::render
