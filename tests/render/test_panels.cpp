// Panels, LiDAR projection, animations and .vti export, checked by content.
#include <gtest/gtest.h>

#include <webp/demux.h>

#include <unistd.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <vtkCellData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataReader.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/animation.h"
#include "render/panels.h"
#include "render/vti.h"

namespace fs = std::filesystem;

namespace hocc::render {
namespace {

ClassSet classes3() {
  ClassSet cs;
  cs.name = "t";
  cs.free_id = 0;
  cs.ignore_id = 255;
  cs.classes = {
      {0, "free", {0, 0, 0}}, {1, "wall", {200, 40, 40}}, {2, "table", {40, 200, 40}}, {3, "person", {40, 40, 200}}};
  cs.evaluated = {1, 2, 3};
  return cs;
}

Rgb at(const cv::Mat& m, double u, double v) {
  const cv::Vec3b p = m.at<cv::Vec3b>(int(std::lround(v)), int(std::lround(u)));
  return {p[2], p[1], p[0]};
}

TEST(ErrorView, ClassifiesAConstructedCase) {
  const ClassSet cs = classes3();
  //                           TP  FP  FN  WC  free ign  TPm  ign-pred
  const std::vector<uint8_t> gt = {1, 0, 2, 3, 0, 255, 1, 2};
  const std::vector<uint8_t> pr = {1, 3, 0, 1, 0, 2, 1, 255};
  ErrorCounts c;
  const auto k = classify_errors(gt, pr, cs, nullptr, &c);
  const std::vector<uint8_t> want = {1, 2, 3, 4, 0, 0, 1, 4};
  EXPECT_EQ(k, want);
  EXPECT_EQ(c.count[0], 2u);
  EXPECT_EQ(c.count[1], 2u);
  EXPECT_EQ(c.count[2], 1u);
  EXPECT_EQ(c.count[3], 1u);
  EXPECT_EQ(c.count[4], 2u);
  const std::vector<uint8_t> mask = {1, 1, 0, 1, 1, 1, 0, 1};
  const auto km = classify_errors(gt, pr, cs, &mask, &c);
  EXPECT_EQ(km, (std::vector<uint8_t>{1, 2, 0, 4, 0, 0, 0, 4}));
  EXPECT_EQ(c.count[3], 0u);
  const std::vector<uint8_t> short_pred = {1, 2};
  EXPECT_THROW(classify_errors(gt, short_pred, cs), InputError);
}

TEST(ErrorView, PaletteColoursAreDistinct) {
  const VoxelPalette p = error_palette();
  EXPECT_FALSE(p.drawn[0]);
  for (int a = 1; a < kNumErrorKinds; ++a) {
    EXPECT_TRUE(p.drawn[a]);
    for (int b = a + 1; b < kNumErrorKinds; ++b) {
      const int d = std::abs(p.color[a][0] - p.color[b][0]) + std::abs(p.color[a][1] - p.color[b][1]) +
                    std::abs(p.color[a][2] - p.color[b][2]);
      EXPECT_GT(d, 90) << a << " vs " << b;
    }
  }
}

TEST(ComparisonPanel, ErrorViewShowsEachKindWhereItsVoxelProjects) {
  const ClassSet cs = classes3();
  const GridSpec g = GridSpec::from_range({-4, -4, -1}, {4, 4, 1}, 0.5);
  std::vector<uint8_t> gt(g.num_voxels(), 0), pr(g.num_voxels(), 0);
  const int cells[4][3] = {{3, 3, 1}, {12, 3, 1}, {3, 12, 1}, {12, 12, 1}};
  gt[g.flat(3, 3, 1)] = 1, pr[g.flat(3, 3, 1)] = 1;      // TP
  pr[g.flat(12, 3, 1)] = 2;                              // FP
  gt[g.flat(3, 12, 1)] = 3;                              // FN
  gt[g.flat(12, 12, 1)] = 2, pr[g.flat(12, 12, 1)] = 3;  // wrong class
  Renderer r;
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  o.lighting = o.edges = o.draw_bounds = o.draw_ego = false;
  o.msaa_samples = 0;
  const ViewCamera cam = ViewCamera::birds_eye(g, 320.0 / 240.0);
  const ComparisonPanel p = comparison_panel(r, g, cs, gt, pr, cam, o);
  EXPECT_EQ(p.counts.count[1], 1u);
  EXPECT_EQ(p.counts.count[2], 1u);
  EXPECT_EQ(p.counts.count[3], 1u);
  EXPECT_EQ(p.counts.count[4], 1u);
  ASSERT_EQ(p.image.cols, 3 * 320);
  ASSERT_GT(p.image.rows, 240 + 34);
  const VoxelPalette ep = error_palette();
  const int title = 34;
  for (int n = 0; n < 4; ++n) {
    const auto uv = cam.project(g.center(cells[n][0], cells[n][1], cells[n][2]), 320, 240);
    ASSERT_TRUE(uv);
    EXPECT_EQ(at(p.image, 2 * 320 + uv->x(), title + uv->y()), ep.color[n + 1]) << "kind " << n + 1;
    // GT panel: the GT class colour, or background where GT is free.
    const uint8_t g_id = gt[g.flat(cells[n][0], cells[n][1], cells[n][2])];
    EXPECT_EQ(at(p.image, uv->x(), title + uv->y()), (g_id ? cs.classes[g_id].color : Rgb{255, 255, 255}));
    const uint8_t p_id = pr[g.flat(cells[n][0], cells[n][1], cells[n][2])];
    EXPECT_EQ(at(p.image, 320 + uv->x(), title + uv->y()), (p_id ? cs.classes[p_id].color : Rgb{255, 255, 255}));
  }
  // The legend below holds swatches of the classes present and of the error kinds.
  const cv::Mat legend = p.image(cv::Rect(0, 240 + title, p.image.cols, p.image.rows - 240 - title));
  for (const Rgb& c : {cs.classes[1].color, cs.classes[2].color, cs.classes[3].color, ep.color[1], ep.color[4]}) {
    cv::Mat m;
    cv::inRange(legend, cv::Scalar(c[2], c[1], c[0]), cv::Scalar(c[2], c[1], c[0]), m);
    EXPECT_GT(cv::countNonZero(m), 100);
  }
  // With masks: the error view over the observed voxels (LiDAR or camera mask: all but the FP
  // voxel) and the one inside the camera mask (the TP and the FN voxel only: 2 voxels, nearly empty,
  // which the caption says), both counted and drawn.
  std::vector<uint8_t> cam_mask(g.num_voxels(), 0), lidar_mask(g.num_voxels(), 0);
  cam_mask[g.flat(3, 3, 1)] = cam_mask[g.flat(3, 12, 1)] = 1;
  lidar_mask[g.flat(3, 12, 1)] = lidar_mask[g.flat(12, 12, 1)] = 1;
  const ComparisonPanel q = comparison_panel(r, g, cs, gt, pr, cam, o, &cam_mask, &lidar_mask);
  ASSERT_TRUE(q.in_camera.has_value());
  EXPECT_EQ(q.observed_voxels, 3u);
  EXPECT_EQ(q.camera_voxels, 2u);
  const std::array<size_t, kNumErrorKinds> observed{0, 1, 0, 1, 1}, in_camera{0, 1, 0, 1, 0};
  for (int k = 1; k < kNumErrorKinds; ++k) {
    EXPECT_EQ(q.counts.count[k], observed[k]) << k;
    EXPECT_EQ(q.in_camera->count[k], in_camera[k]) << k;
  }
  ASSERT_EQ(q.image.cols, 2 * 320);  // 2 x 2: GT | prediction over the two error views
  const int row2 = 240 + title + title;
  for (int n = 0; n < 4; ++n) {
    const auto uv = cam.project(g.center(cells[n][0], cells[n][1], cells[n][2]), 320, 240);
    EXPECT_EQ(at(q.image, uv->x(), row2 + uv->y()), (observed[n + 1] ? ep.color[n + 1] : Rgb{255, 255, 255}))
        << "observed voxels, kind " << n + 1;
    EXPECT_EQ(at(q.image, 320 + uv->x(), row2 + uv->y()), (in_camera[n + 1] ? ep.color[n + 1] : Rgb{255, 255, 255}))
        << "inside the camera mask, kind " << n + 1;
  }
  const std::string cap = q.summary();
  EXPECT_NE(cap.find("observed voxels (3, in the LiDAR or camera mask): TP 1, FP 0, FN 1, wrong class 1"),
            std::string::npos)
      << cap;
  EXPECT_NE(cap.find("inside the camera mask (2 voxels): TP 1, FP 0, FN 1, wrong class 0"), std::string::npos) << cap;
  EXPECT_NE(cap.find("nearly empty"), std::string::npos) << cap;
  EXPECT_EQ(p.summary(), "errors over every voxel: TP 1, FP 1, FN 1, wrong class 1");
}

TEST(CameraImages, MosaicInRigOrderAndPanoramaByYaw) {
  std::vector<cv::Mat> imgs;
  std::vector<std::string> names;
  std::vector<CameraSensor> cams;
  const double yaws_deg[6] = {0, 60, -60, 120, -120, 180};
  for (int n = 0; n < 6; ++n) {
    imgs.emplace_back(96, 120, CV_8UC3, cv::Scalar(40 * n, 255 - 40 * n, 100));
    names.push_back("cam" + std::to_string(n));
    CameraSensor c;
    c.name = names.back();
    // Optical axis (camera z) along the yaw in the ego xy plane.
    const double y = yaws_deg[n] * M_PI / 180;
    Eigen::Matrix3d R;
    R.col(2) = Eigen::Vector3d(std::cos(y), std::sin(y), 0);
    R.col(1) = Eigen::Vector3d(0, 0, -1);
    R.col(0) = R.col(1).cross(R.col(2));
    c.T_ego_from_cam = Transform::Identity();
    c.T_ego_from_cam.linear() = R;
    cams.push_back(c);
  }
  const cv::Mat m = camera_mosaic(imgs, names, 240);
  ASSERT_EQ(m.cols, 3 * 240);
  ASSERT_EQ(m.rows, 2 * 192);
  for (int n = 0; n < 6; ++n) {
    const cv::Vec3b p = m.at<cv::Vec3b>((n / 3) * 192 + 150, (n % 3) * 240 + 200);
    EXPECT_EQ(p, cv::Vec3b(40 * n, 255 - 40 * n, 100)) << n;
  }
  const cv::Mat pano = panorama_strip(imgs, cams, 96);
  ASSERT_EQ(pano.rows, 96);
  ASSERT_EQ(pano.cols, 6 * 120 + 5 * 2);
  const int order[6] = {5, 3, 1, 0, 2, 4};  // yaw 180, 120, 60, 0, -60, -120
  for (int t = 0; t < 6; ++t) {
    const cv::Vec3b p = pano.at<cv::Vec3b>(80, t * 122 + 100);
    EXPECT_EQ(p, cv::Vec3b(40 * order[t], 255 - 40 * order[t], 100)) << t;
  }
}

TEST(Lidar, PointsProjectThroughTheCameraModel) {
  CameraModel cam;
  cam.type = CameraModel::Type::kPinhole;
  cam.width = 200;
  cam.height = 100;
  cam.fx = cam.fy = 100;
  cam.cx = 99.5;
  cam.cy = 49.5;
  Transform T_ego_from_cam = Transform::Identity();  // looking along ego +x
  T_ego_from_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_ego_from_cam.translation() = Eigen::Vector3d(0.1, 0, 0.2);
  cv::Mat img(100, 200, CV_8UC3, cv::Scalar(0, 0, 0));
  // Two points ahead (one 1 m to the right), one behind the camera.
  const std::vector<Eigen::Vector3f> pts = {{5.1f, 0.0f, 0.2f}, {5.1f, -1.0f, 0.2f}, {-3.0f, 0.0f, 0.0f}};
  const std::vector<Rgb> cols = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  const size_t n = draw_points_in_image(img, cam, T_ego_from_cam, Transform::Identity(), pts, &cols, 20, 1);
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(at(img, 99.5 - 0.5, 49.5 - 0.5), (Rgb{255, 0, 0}));
  EXPECT_EQ(at(img, 99 + 20, 49), (Rgb{0, 255, 0}));  // u = cx + fx * 1 / 5
  // A head pitched down by 90 deg moves the view: nothing ahead lands any more.
  cv::Mat img2(100, 200, CV_8UC3, cv::Scalar(0, 0, 0));
  const Transform tilt = make_transform_rpy({0, 0, 0}, 0, M_PI / 2, 0);
  EXPECT_EQ(draw_points_in_image(img2, cam, T_ego_from_cam, tilt, {{5.1f, 0.0f, 0.2f}}, nullptr, 20, 1), 0u);
}

TEST(Lidar, ColouringByClassHeightIntensity) {
  const ClassSet cs = classes3();
  const std::vector<Eigen::Vector3f> xyz = {{0, 0, -1}, {0, 0, 1}};
  const auto byc = color_points(xyz, {2, 3}, {}, PointColoring::kClass, cs, -1, 1);
  EXPECT_EQ(byc[0], cs.classes[2].color);
  EXPECT_EQ(byc[1], cs.classes[3].color);
  const auto byh = color_points(xyz, {}, {}, PointColoring::kHeight, cs, -1, 1);
  EXPECT_EQ(byh[0], turbo(0));
  EXPECT_EQ(byh[1], turbo(1));
  EXPECT_NE(byh[0], byh[1]);
  const auto byi = color_points(xyz, {}, {0.5f, 1.0f}, PointColoring::kIntensity, cs, -1, 1);
  EXPECT_EQ(byi[0], turbo(0.5));
  EXPECT_THROW(color_points(xyz, {1}, {}, PointColoring::kClass, cs, -1, 1), InputError);
  EXPECT_THROW(parse_point_coloring("rainbow"), InputError);
  const auto ego = lidar_to_ego({{1, 0, 0}}, make_transform_rpy({0, 0, 0.5}, 0, 0, M_PI / 2), Transform::Identity());
  EXPECT_NEAR(ego[0].x(), 0, 1e-6);
  EXPECT_NEAR(ego[0].y(), 1, 1e-6);
  EXPECT_NEAR(ego[0].z(), 0.5, 1e-6);
}

TEST(Animation, AnimatedWebpDecodesToTheFrames) {
  std::vector<cv::Mat> frames;
  for (int n = 0; n < 3; ++n)
    frames.emplace_back(48, 64, CV_8UC3, cv::Scalar(200 * (n == 0), 200 * (n == 1), 200 * (n == 2)));
  AnimationOptions o;
  o.lossless = true;
  const std::string bytes = encode_animated_webp(frames, o);
  EXPECT_EQ(bytes, encode_animated_webp(frames, o));  // deterministic
  WebPData data{reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()};
  WebPAnimDecoderOptions dopt;
  ASSERT_TRUE(WebPAnimDecoderOptionsInit(&dopt));
  dopt.color_mode = MODE_RGBA;
  WebPAnimDecoder* dec = WebPAnimDecoderNew(&data, &dopt);
  ASSERT_NE(dec, nullptr);
  WebPAnimInfo info;
  ASSERT_TRUE(WebPAnimDecoderGetInfo(dec, &info));
  EXPECT_EQ(info.frame_count, 3u);
  EXPECT_EQ(info.canvas_width, 64u);
  EXPECT_EQ(info.canvas_height, 48u);
  int n = 0;
  while (WebPAnimDecoderHasMoreFrames(dec)) {
    uint8_t* buf = nullptr;
    int ts = 0;
    ASSERT_TRUE(WebPAnimDecoderGetNext(dec, &buf, &ts));
    const uint8_t* px = buf + (20 * 64 + 30) * 4;  // RGBA
    EXPECT_EQ(px[0], n == 2 ? 200 : 0);            // red channel: frame 2 was BGR (0, 0, 200)
    EXPECT_EQ(px[2], n == 0 ? 200 : 0);
    EXPECT_EQ(ts, 100 * (n + 1));
    ++n;
  }
  EXPECT_EQ(n, 3);
  WebPAnimDecoderDelete(dec);
  EXPECT_THROW(encode_animated_webp({}, o), InputError);
  frames.emplace_back(10, 10, CV_8UC3);
  EXPECT_THROW(encode_animated_webp(frames, o), InputError);
}

// Read back with VTK's own reader, as ParaView does: geometry, array names, cell order and values.
TEST(Vti, ReadsBackInVtkWithGeometryArraysAndCellOrder) {
  const GridSpec g = GridSpec::from_range({-1, -2, -0.5}, {1, 2, 0.5}, 0.25);  // 8 x 16 x 4
  std::vector<uint8_t> sem(g.num_voxels(), 0), mask(g.num_voxels(), 1);
  sem[g.flat(5, 9, 2)] = 7;
  sem[g.flat(0, 0, 3)] = 3;
  mask[g.flat(7, 15, 0)] = 0;
  const ClassSet cs = classes3();
  const fs::path dir = fs::temp_directory_path() / ("hocc_vti_test_" + std::to_string(::getpid()));
  const fs::path file = dir / "grid.vti";
  write_vti(file, g, {{"semantics", &sem}, {"mask_camera", &mask}}, &cs);
  const std::string b = read_file(file);
  EXPECT_EQ(b.rfind("<?xml version=\"1.0\"?>\n<!-- hocc occupancy grid", 0), 0u) << b.substr(0, 200);
  for (const auto& c : cs.classes) EXPECT_NE(b.find(" " + std::to_string(int(c.id)) + "=" + c.name), std::string::npos);

  vtkNew<vtkXMLImageDataReader> reader;
  ASSERT_TRUE(reader->CanReadFile(file.c_str()));
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* im = reader->GetOutput();
  int ext[6];
  im->GetExtent(ext);
  EXPECT_EQ(std::vector<int>(ext, ext + 6), (std::vector<int>{0, 8, 0, 16, 0, 4}));
  double origin[3], spacing[3];
  im->GetOrigin(origin);
  im->GetSpacing(spacing);
  EXPECT_DOUBLE_EQ(origin[0], -1);
  EXPECT_DOUBLE_EQ(origin[1], -2);
  EXPECT_DOUBLE_EQ(origin[2], -0.5);
  for (double s : spacing) EXPECT_DOUBLE_EQ(s, 0.25);
  vtkCellData* cd = im->GetCellData();
  ASSERT_EQ(cd->GetNumberOfArrays(), 2);
  ASSERT_NE(cd->GetScalars(), nullptr);
  EXPECT_STREQ(cd->GetScalars()->GetName(), "semantics");
  auto* s = vtkUnsignedCharArray::SafeDownCast(cd->GetArray("semantics"));
  auto* m = vtkUnsignedCharArray::SafeDownCast(cd->GetArray("mask_camera"));
  ASSERT_NE(s, nullptr);
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(s->GetNumberOfTuples(), vtkIdType(g.num_voxels()));
  // The cell at voxel (i, j, k), through VTK's own indexing.
  auto cell = [&](vtkUnsignedCharArray* a, int i, int j, int k) {
    int ijk[3] = {i, j, k};
    return a->GetValue(im->ComputeCellId(ijk));
  };
  EXPECT_EQ(cell(s, 5, 9, 2), 7);
  EXPECT_EQ(cell(s, 0, 0, 3), 3);
  EXPECT_EQ(cell(s, 9 % 8, 5, 2), 0);
  EXPECT_EQ(cell(m, 7, 15, 0), 0);
  EXPECT_EQ(cell(m, 6, 15, 0), 1);
  size_t nonzero = 0;
  for (vtkIdType c = 0; c < s->GetNumberOfTuples(); ++c) nonzero += s->GetValue(c) != 0;
  EXPECT_EQ(nonzero, 2u);
  std::vector<uint8_t> bad(3);
  EXPECT_THROW(vti_bytes(g, {{"bad", &bad}}), InputError);
  EXPECT_THROW(vti_bytes(g, {}), InputError);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace hocc::render
