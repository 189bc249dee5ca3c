// JSON and PNG views of a rig's coverage.
#include "data/rig/coverage_output.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/rig/coverage_files.h"

namespace hocc::rig {

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Colours (BGR) of the floor map's classes.
const cv::Scalar kBoth(80, 175, 76), kCameras(229, 136, 30), kLidar(0, 152, 255), kNeither(48, 48, 48),
    kLost(54, 67, 244), kText(235, 235, 235);
constexpr int kCellPx = 8;    // floor map: pixels per floor cell
constexpr int kTitlePx = 28;  // title band
constexpr int kLegendPx = 26;

/// A band with the title above `img` and legend entries below it, wide enough for both.
cv::Mat framed(const cv::Mat& img, const std::string& title,
               const std::vector<std::pair<std::string, cv::Scalar>>& legend) {
  const auto text_width = [](const std::string& s, double scale) {
    int base = 0;
    return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
  };
  int legend_w = 6;
  for (const auto& entry : legend) legend_w += 18 + text_width(entry.first, 0.4) + 12;
  const int width = std::max({img.cols, text_width(title, 0.5) + 12, legend_w});
  cv::Mat out(img.rows + kTitlePx + kLegendPx, width, CV_8UC3, cv::Scalar(24, 24, 24));
  img.copyTo(out(cv::Rect((width - img.cols) / 2, kTitlePx, img.cols, img.rows)));
  cv::putText(out, title, {6, 19}, cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
  int x = 6;
  const int y = kTitlePx + img.rows + 6;
  for (const auto& [name, colour] : legend) {
    cv::rectangle(out, cv::Rect(x, y, 14, 14), colour, cv::FILLED);
    x += 18;
    cv::putText(out, name, {x, y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1, cv::LINE_AA);
    x += text_width(name, 0.4) + 12;
  }
  return out;
}

/// Circles at the floor radii and a cross below the head, on a map of `cells` cells.
void draw_rings(cv::Mat& img, int cells, double cell_m, const std::vector<double>& radii) {
  const cv::Point c(cells * kCellPx / 2, cells * kCellPx / 2);
  for (double r : radii)
    cv::circle(img, c, int(std::lround(r / cell_m * kCellPx)), cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::drawMarker(img, c, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 10, 1);
}

std::string pct(double f) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100 * f);
  return b;
}

cv::Mat floor_map(const RigCoverage& rc, const PoseCoverage& pc, const PoseCoverage& none, const CoverageOptions& opt) {
  const int n = pc.map_cells;
  cv::Mat img(n * kCellPx, n * kCellPx, CV_8UC3);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const size_t q = size_t(r) * n + c;
      const bool cam = pc.floor_camera_bits[q] != 0, lid = pc.floor_lidar[q] != 0;
      cv::Scalar col = cam && lid ? kBoth : cam ? kCameras : lid ? kLidar : kNeither;
      if (!cam && none.floor_camera_bits[q] != 0) col = kLost;
      if (pc.floor_body[q]) col = 0.5 * col + 0.5 * cv::Scalar(220, 220, 220);
      cv::rectangle(img, cv::Rect(c * kCellPx, r * kCellPx, kCellPx, kCellPx), col, cv::FILLED);
    }
  draw_rings(img, n, opt.grid.voxel_m, opt.floor_radii_m);
  const FloorDisc& d = pc.floor.back();
  char radius[32];
  std::snprintf(radius, sizeof radius, "%.1f m", d.radius_m);
  const std::string title = rc.rig + ", " + pc.pose + ": floor within " + radius + " seen by cameras " + pct(d.camera) +
                            ", LiDAR " + pct(d.lidar);
  return framed(img, title,
                {{"both", kBoth},
                 {"cameras", kCameras},
                 {"LiDAR", kLidar},
                 {"blind", kNeither},
                 {"lost to body", kLost},
                 {"body above", cv::Scalar(220, 220, 220)}});
}

/// Share of each grid column's voxels with value > 0, as a viridis image (forward up, left left).
cv::Mat column_view(const GridSpec& g, const std::vector<uint8_t>& v) {
  cv::Mat share(g.dims.x(), g.dims.y(), CV_8UC1);
  for (int i = 0; i < g.dims.x(); ++i)
    for (int j = 0; j < g.dims.y(); ++j) {
      int seen = 0;
      for (int k = 0; k < g.dims.z(); ++k) seen += v[g.flat(i, j, k)] > 0;
      share.at<uint8_t>(g.dims.x() - 1 - i, g.dims.y() - 1 - j) = uint8_t(std::lround(255.0 * seen / g.dims.z()));
    }
  cv::Mat col, big;
  cv::applyColorMap(share, col, cv::COLORMAP_VIRIDIS);
  const int scale = std::max(1, 300 / std::max(g.dims.x(), g.dims.y()));
  cv::resize(col, big, {}, scale, scale, cv::INTER_NEAREST);
  return big;
}

cv::Mat top_view(const RigCoverage& rc, const PoseCoverage& pc, const CoverageOptions& opt) {
  const cv::Mat a = column_view(opt.grid, pc.voxel_cameras), b = column_view(opt.grid, pc.voxel_lidar);
  cv::Mat both(a.rows, a.cols + 8 + b.cols, CV_8UC3, cv::Scalar(24, 24, 24));
  a.copyTo(both(cv::Rect(0, 0, a.cols, a.rows)));
  b.copyTo(both(cv::Rect(a.cols + 8, 0, b.cols, b.rows)));
  const std::string title = rc.rig + ", " + pc.pose + ": grid seen by cameras " + pct(pc.grid_camera) +
                            " (left), LiDAR " + pct(pc.grid_lidar) + " (right)";
  cv::Mat lo, hi;
  cv::applyColorMap(cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)), lo, cv::COLORMAP_VIRIDIS);
  cv::applyColorMap(cv::Mat(1, 1, CV_8UC1, cv::Scalar(255)), hi, cv::COLORMAP_VIRIDIS);
  const auto bgr = [](const cv::Mat& m) {
    const cv::Vec3b p = m.at<cv::Vec3b>(0, 0);
    return cv::Scalar(p[0], p[1], p[2]);
  };
  return framed(both, title, {{"no voxel of the column seen", bgr(lo)}, {"every voxel", bgr(hi)}});
}

cv::Scalar palette(size_t c) {
  static const cv::Scalar p[] = {{75, 25, 230},  {75, 180, 60},  {25, 225, 255}, {200, 130, 0},
                                 {48, 130, 245}, {180, 30, 145}, {240, 240, 70}, {230, 50, 240}};
  return p[c % 8];
}

cv::Mat footprints(const RigCoverage& rc, const PoseCoverage& none, const CoverageOptions& opt,
                   const std::vector<std::string>& cameras) {
  // Grey by how many cameras see a cell; each camera's footprint outlined in its colour.
  const int n = none.map_cells;
  const cv::Scalar kGrey[] = {kNeither, {90, 90, 90}, {135, 135, 135}, {180, 180, 180}};
  cv::Mat img(n * kCellPx, n * kCellPx, CV_8UC3, kNeither);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const int count = __builtin_popcount(none.floor_camera_bits[size_t(r) * n + c]);
      cv::rectangle(img, cv::Rect(c * kCellPx, r * kCellPx, kCellPx, kCellPx), kGrey[std::min(count, 3)], cv::FILLED);
    }
  for (size_t k = 0; k < cameras.size(); ++k) {
    cv::Mat mask(n * kCellPx, n * kCellPx, CV_8UC1, cv::Scalar(0));
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (none.floor_camera_bits[size_t(r) * n + c] >> k & 1u)
          mask(cv::Rect(c * kCellPx, r * kCellPx, kCellPx, kCellPx)).setTo(255);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, palette(k), 2);
  }
  draw_rings(img, n, opt.grid.voxel_m, opt.floor_radii_m);
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (size_t k = 0; k < cameras.size(); ++k) legend.push_back({cameras[k], palette(k)});
  return framed(img, rc.rig + ": each camera's floor footprint, no body (grey: seen by 1 / 2 / 3+ cameras)", legend);
}

}  // namespace

nlohmann::json coverage_json(const RigCoverage& rc, const CoverageOptions& opt) {
  nlohmann::json j;
  j["rig"] = rc.rig;
  j["world"] = rc.world;
  j["grid"] = {{"range_m",
                {opt.grid.min_m.x(), opt.grid.min_m.y(), opt.grid.min_m.z(), opt.grid.max_m.x(), opt.grid.max_m.y(),
                 opt.grid.max_m.z()}},
               {"voxel_m", opt.grid.voxel_m}};
  j["poses"] = nlohmann::json::array();
  for (const PoseCoverage& p : rc.poses) {
    nlohmann::json pj;
    pj["pose"] = p.pose;
    pj["grid"] = {{"camera", p.grid_camera}, {"camera2", p.grid_camera2},         {"lidar", p.grid_lidar},
                  {"both", p.grid_both},     {"lost_camera", p.grid_lost_camera}, {"lost_lidar", p.grid_lost_lidar}};
    pj["floor"] = nlohmann::json::array();
    for (const FloorDisc& d : p.floor)
      pj["floor"].push_back({{"radius_m", d.radius_m},
                             {"camera", d.camera},
                             {"lidar", d.lidar},
                             {"both", d.both},
                             {"either", d.either},
                             {"lost_camera", d.lost_camera}});
    pj["camera_floor_min_m"] = num(p.camera_floor_min_m);
    pj["lidar_floor_min_m"] = num(p.lidar_floor_min_m);
    pj["lidar_beams_on_body"] = p.lidar_beams_on_body;
    pj["cameras"] = nlohmann::json::array();
    for (const CameraCoverage& c : p.cameras)
      pj["cameras"].push_back({{"name", c.name},
                               {"grid", c.grid},
                               {"floor", c.floor},
                               {"body_pixels", c.body_pixels},
                               {"floor_min_m", num(c.floor_min_m)}});
    j["poses"].push_back(pj);
  }
  j["overlaps"] = nlohmann::json::array();
  for (const CameraOverlap& o : rc.overlaps)
    j["overlaps"].push_back({{"a", o.a},
                             {"b", o.b},
                             {"horizon_deg", o.horizon_deg},
                             {"share_a", o.share_a},
                             {"center_row_px", o.center_row_px}});
  return j;
}

std::vector<std::string> write_coverage_images(const RigCoverage& rc, const CoverageOptions& opt,
                                               const std::filesystem::path& dir) {
  std::vector<std::string> files;
  if (rc.poses.empty() || rc.poses.front().pose != "none") throw std::logic_error("coverage without the none pose");
  const PoseCoverage& none = rc.poses.front();
  for (const PoseCoverage& p : rc.poses) {
    files.push_back(floor_map_file(p.pose));
    write_png(dir / files.back(), floor_map(rc, p, none, opt));
    files.push_back(top_view_file(p.pose));
    write_png(dir / files.back(), top_view(rc, p, opt));
  }
  std::vector<std::string> names;
  for (const CameraCoverage& c : none.cameras) names.push_back(c.name);
  files.push_back(kFootprintsFile);
  write_png(dir / files.back(), footprints(rc, none, opt, names));
  return files;
}

}  // namespace hocc::rig
