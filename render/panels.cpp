#include "render/panels.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"

#include "core/error.h"

namespace hocc::render {

// ---------------------------------------------------------------- error view

std::vector<uint8_t> classify_errors(const std::vector<uint8_t>& gt, const std::vector<uint8_t>& pred,
                                     const ClassSet& cs, const std::vector<uint8_t>* mask, ErrorCounts* counts) {
  if (gt.size() != pred.size())
    throw InputError("error view: ground truth has " + std::to_string(gt.size()) + " voxels, prediction " +
                     std::to_string(pred.size()));
  if (mask && !mask->empty() && mask->size() != gt.size())
    throw InputError("error view: mask has " + std::to_string(mask->size()) + " voxels, ground truth " +
                     std::to_string(gt.size()));
  const bool use_mask = mask && !mask->empty();
  std::vector<uint8_t> out(gt.size(), 0);
  ErrorCounts c;
  for (size_t n = 0; n < gt.size(); ++n) {
    ErrorKind k = ErrorKind::kNone;
    const uint8_t g = gt[n], p = pred[n];
    if (g != cs.ignore_id && (!use_mask || (*mask)[n])) {
      const bool go = g != cs.free_id, po = p != cs.free_id;
      if (go && po) k = g == p ? ErrorKind::kTruePositive : ErrorKind::kWrongClass;
      else if (go) k = ErrorKind::kFalseNegative;
      else if (po) k = ErrorKind::kFalsePositive;
    }
    out[n] = static_cast<uint8_t>(k);
    ++c.count[static_cast<int>(k)];
  }
  if (counts) *counts = c;
  return out;
}

VoxelPalette error_palette() {
  VoxelPalette p;
  p.drawn.fill(false);
  p.color.fill({255, 0, 255});
  p.color[1] = {0, 158, 115};    // TP: bluish green
  p.color[2] = {213, 94, 0};     // FP: vermillion
  p.color[3] = {0, 114, 178};    // FN: blue
  p.color[4] = {204, 121, 167};  // wrong class: reddish purple
  for (int k = 1; k < kNumErrorKinds; ++k) p.drawn[k] = true;
  return p;
}

const char* error_kind_name(ErrorKind k) {
  switch (k) {
    case ErrorKind::kTruePositive: return "true positive";
    case ErrorKind::kFalsePositive: return "false positive";
    case ErrorKind::kFalseNegative: return "false negative";
    case ErrorKind::kWrongClass: return "wrong class";
    default: return "none";
  }
}

// ---------------------------------------------------------------- titles and legends

namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }
}  // namespace

cv::Mat with_title(const cv::Mat& img, const std::string& title) {
  const int bar = 34;
  cv::Mat out(img.rows + bar, img.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, bar, img.cols, img.rows)));
  cv::putText(out, title, cv::Point(10, 24), kFont, 0.7, cv::Scalar(30, 30, 30), 2, cv::LINE_AA);
  return out;
}

cv::Mat legend_strip(const std::vector<std::pair<Rgb, std::string>>& entries, int width) {
  const int row_h = 26, sw = 16, pad = 10;
  const double scale = 0.5;
  // Lay entries out left to right, wrapping when the row is full.
  std::vector<cv::Point> at;
  int x = pad, y = 0;
  for (const auto& e : entries) {
    int base = 0;
    const int tw = cv::getTextSize(e.second, kFont, scale, 1, &base).width;
    const int w = sw + 6 + tw + 18;
    if (x + w > width && x > pad) {
      x = pad;
      y += row_h;
    }
    at.emplace_back(x, y);
    x += w;
  }
  const int rows = entries.empty() ? 1 : y / row_h + 1;
  cv::Mat out(rows * row_h + 6, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < entries.size(); ++i) {
    const cv::Point p = at[i] + cv::Point(0, 5);
    cv::rectangle(out, cv::Rect(p.x, p.y, sw, sw), bgr(entries[i].first), cv::FILLED);
    cv::rectangle(out, cv::Rect(p.x, p.y, sw, sw), cv::Scalar(60, 60, 60), 1);
    cv::putText(out, entries[i].second, cv::Point(p.x + sw + 6, p.y + 13), kFont, scale, cv::Scalar(30, 30, 30), 1,
                cv::LINE_AA);
  }
  return out;
}

std::vector<std::pair<Rgb, std::string>> class_legend(const ClassSet& cs,
                                                      const std::vector<const std::vector<uint8_t>*>& arrays) {
  std::array<bool, 256> present{};
  for (const auto* a : arrays)
    if (a)
      for (uint8_t v : *a) present[v] = true;
  std::vector<std::pair<Rgb, std::string>> out;
  for (const auto& c : cs.classes)
    if (present[c.id] && c.id != cs.free_id && c.id != cs.ignore_id) out.emplace_back(c.color, c.name);
  for (int id = cs.num_ids(); id < 256; ++id)
    if (present[id] && id != cs.ignore_id) out.emplace_back(Rgb{255, 0, 255}, "unknown id " + std::to_string(id));
  return out;
}

namespace {
std::string count_text(const ErrorCounts& c) {
  return "TP " + std::to_string(c.count[1]) + ", FP " + std::to_string(c.count[2]) + ", FN " +
         std::to_string(c.count[3]) + ", wrong class " + std::to_string(c.count[4]);
}
std::vector<std::pair<Rgb, std::string>> error_legend(const ErrorCounts& c, const std::string& view) {
  const VoxelPalette ep = error_palette();
  std::vector<std::pair<Rgb, std::string>> e;
  for (int k = 1; k < kNumErrorKinds; ++k)
    e.emplace_back(ep.color[k], std::string(error_kind_name(ErrorKind(k))) + " (" + std::to_string(c.count[k]) + ")");
  e.front().second = view + ": " + e.front().second;
  return e;
}
}  // namespace

std::string ComparisonPanel::summary() const {
  std::string s = observed_voxels ? "errors over the observed voxels (" + std::to_string(observed_voxels) +
                                        ", in the LiDAR or camera mask): "
                                  : "errors over every voxel: ";
  s += count_text(counts);
  if (!in_camera) return s;
  s += "; inside the camera mask (" + std::to_string(camera_voxels) + " voxels): " + count_text(*in_camera);
  if (camera_voxels < 10 || camera_voxels * 1000 < grid_voxels)
    s += ". The camera mask is nearly empty: the cameras saw almost nothing of this frame (something covers "
         "them), so the in-mask view and the metrics say little about it";
  return s;
}

std::vector<uint8_t> observed_mask(size_t voxels, const std::vector<uint8_t>* mask_camera,
                                   const std::vector<uint8_t>* mask_lidar) {
  std::vector<uint8_t> observed;
  for (const auto* m : {mask_camera, mask_lidar}) {
    if (!m || m->empty()) continue;
    if (m->size() != voxels)
      throw InputError("error view: mask has " + std::to_string(m->size()) + " voxels, ground truth " +
                       std::to_string(voxels));
    if (observed.empty()) observed.assign(voxels, 0);
    for (size_t v = 0; v < voxels; ++v) observed[v] |= (*m)[v] != 0;
  }
  return observed;
}

ComparisonPanel comparison_panel(Renderer& renderer, const GridSpec& grid, const ClassSet& cs,
                                 const std::vector<uint8_t>& gt, const std::vector<uint8_t>& pred,
                                 const ViewCamera& camera, const RenderOptions& options,
                                 const std::vector<uint8_t>* mask_camera, const std::vector<uint8_t>* mask_lidar) {
  ComparisonPanel out;
  out.grid_voxels = gt.size();
  const VoxelPalette pal = VoxelPalette::from_classes(cs);
  const bool has_cam = mask_camera && !mask_camera->empty();
  const std::vector<uint8_t> observed = observed_mask(gt.size(), mask_camera, mask_lidar);
  for (uint8_t v : observed) out.observed_voxels += v;
  const std::vector<uint8_t> err = classify_errors(gt, pred, cs, observed.empty() ? nullptr : &observed, &out.counts);
  const std::string first = observed.empty() ? "errors, every voxel" : "errors, observed voxels (LiDAR or camera)";
  const cv::Mat a = with_title(render_grid(renderer, grid, gt, pal, camera, options), "ground truth");
  const cv::Mat b = with_title(render_grid(renderer, grid, pred, pal, camera, options), "prediction");
  const cv::Mat c = with_title(render_grid(renderer, grid, err, error_palette(), camera, options), first);
  cv::Mat body;
  if (has_cam) {
    ErrorCounts in;
    const std::vector<uint8_t> err_in = classify_errors(gt, pred, cs, mask_camera, &in);
    out.in_camera = in;
    for (uint8_t v : *mask_camera) out.camera_voxels += v != 0;
    const cv::Mat d = with_title(render_grid(renderer, grid, err_in, error_palette(), camera, options),
                                 "errors, inside the camera mask (" + std::to_string(out.camera_voxels) + " voxels)");
    cv::Mat top, bottom;
    cv::hconcat(std::vector<cv::Mat>{a, b}, top);
    cv::hconcat(std::vector<cv::Mat>{c, d}, bottom);
    cv::vconcat(std::vector<cv::Mat>{top, bottom}, body);
  } else {
    cv::hconcat(std::vector<cv::Mat>{a, b, c}, body);
  }
  std::vector<cv::Mat> rows{
      body, legend_strip(class_legend(cs, {&gt, &pred}), body.cols),
      legend_strip(error_legend(out.counts, observed.empty() ? "every voxel" : "observed"), body.cols)};
  if (out.in_camera) rows.push_back(legend_strip(error_legend(*out.in_camera, "camera mask"), body.cols));
  cv::vconcat(rows, out.image);
  return out;
}

// ---------------------------------------------------------------- camera images

namespace {
cv::Mat labelled(const cv::Mat& img, const std::string& name) {
  cv::Mat out = img.clone();
  int base = 0;
  const double scale = std::max(0.45, img.cols / 600.0);
  const cv::Size ts = cv::getTextSize(name, kFont, scale, 1, &base);
  cv::rectangle(out, cv::Rect(0, 0, ts.width + 12, ts.height + base + 10), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(out, name, cv::Point(6, ts.height + 5), kFont, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return out;
}
cv::Mat as_bgr(const cv::Mat& m, const std::string& what) {
  if (m.empty()) throw InputError(what + ": empty image");
  if (m.type() == CV_8UC3) return m;
  cv::Mat out;
  if (m.type() == CV_8UC1) cv::cvtColor(m, out, cv::COLOR_GRAY2BGR);
  else if (m.type() == CV_8UC4) cv::cvtColor(m, out, cv::COLOR_BGRA2BGR);
  else throw InputError(what + ": expected an 8-bit image");
  return out;
}
}  // namespace

cv::Mat camera_mosaic(const std::vector<cv::Mat>& images, const std::vector<std::string>& names, int tile_width,
                      int columns) {
  if (images.empty()) throw InputError("camera mosaic: no images");
  if (names.size() != images.size()) throw std::invalid_argument("camera_mosaic: one name per image");
  columns = std::max(1, std::min<int>(columns, int(images.size())));
  // Tiles share the height of the first image scaled to tile_width.
  const cv::Mat first = as_bgr(images[0], names[0]);
  const int tile_h = std::max(1, int(std::lround(double(first.rows) * tile_width / first.cols)));
  const int rows = int((images.size() + columns - 1) / columns);
  cv::Mat out(rows * tile_h, columns * tile_width, CV_8UC3, cv::Scalar(40, 40, 40));
  for (size_t n = 0; n < images.size(); ++n) {
    cv::Mat t;
    cv::resize(as_bgr(images[n], names[n]), t, cv::Size(tile_width, tile_h), 0, 0, cv::INTER_AREA);
    labelled(t, names[n])
        .copyTo(out(cv::Rect(int(n % columns) * tile_width, int(n / columns) * tile_h, tile_width, tile_h)));
  }
  return out;
}

cv::Mat panorama_strip(const std::vector<cv::Mat>& images, const std::vector<CameraSensor>& cameras, int height) {
  if (images.empty()) throw InputError("panorama: no images");
  if (images.size() != cameras.size()) throw std::invalid_argument("panorama_strip: one camera per image");
  std::vector<double> yaw(images.size());
  for (size_t n = 0; n < images.size(); ++n) {
    const Eigen::Vector3d axis = cameras[n].T_ego_from_cam.linear().col(2);  // optical axis in ego
    yaw[n] = std::atan2(axis.y(), axis.x());
  }
  std::vector<size_t> order(images.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return yaw[a] > yaw[b]; });
  std::vector<cv::Mat> tiles;
  for (size_t n : order) {
    const cv::Mat im = as_bgr(images[n], cameras[n].name);
    cv::Mat t;
    cv::resize(im, t, cv::Size(std::max(1, int(std::lround(double(im.cols) * height / im.rows))), height), 0, 0,
               cv::INTER_AREA);
    char buf[64];
    std::snprintf(buf, sizeof(buf), " (yaw %+.0f)", yaw[n] * 180 / M_PI);
    tiles.push_back(labelled(t, cameras[n].name + buf));
    tiles.push_back(cv::Mat(height, 2, CV_8UC3, cv::Scalar(255, 255, 255)));
  }
  tiles.pop_back();
  cv::Mat out;
  cv::hconcat(tiles, out);
  return out;
}

// ---------------------------------------------------------------- LiDAR

PointColoring parse_point_coloring(const std::string& s) {
  if (s == "class") return PointColoring::kClass;
  if (s == "height") return PointColoring::kHeight;
  if (s == "intensity") return PointColoring::kIntensity;
  throw InputError("point colouring '" + s + "': expected class, height or intensity");
}

Rgb turbo(double t) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(0, i) = uint8_t(i);
    cv::Mat c;
    cv::applyColorMap(ramp, c, cv::COLORMAP_TURBO);
    return c;
  }();
  const int i = std::clamp(int(std::lround(std::clamp(t, 0.0, 1.0) * 255)), 0, 255);
  const cv::Vec3b v = lut.at<cv::Vec3b>(0, i);
  return {v[2], v[1], v[0]};
}

std::vector<Rgb> color_points(const std::vector<Eigen::Vector3f>& xyz, const std::vector<uint8_t>& labels,
                              const std::vector<float>& intensity, PointColoring mode, const ClassSet& cs,
                              double z_min_m, double z_max_m) {
  std::vector<Rgb> out(xyz.size());
  const VoxelPalette pal = VoxelPalette::from_classes(cs);
  if (mode == PointColoring::kClass && labels.size() != xyz.size())
    throw InputError("LiDAR colouring by class: " + std::to_string(labels.size()) + " labels for " +
                     std::to_string(xyz.size()) + " points");
  if (mode == PointColoring::kIntensity && intensity.size() != xyz.size())
    throw InputError("LiDAR colouring by intensity: " + std::to_string(intensity.size()) + " values for " +
                     std::to_string(xyz.size()) + " points");
  const double dz = std::max(1e-6, z_max_m - z_min_m);
  for (size_t n = 0; n < xyz.size(); ++n) {
    switch (mode) {
      case PointColoring::kClass: {
        const uint8_t l = labels[n];
        out[n] = l == cs.free_id || l == cs.ignore_id || l == kEgoBodyLabel ? Rgb{150, 150, 150} : pal.color[l];
        break;
      }
      case PointColoring::kHeight: out[n] = turbo((xyz[n].z() - z_min_m) / dz); break;
      case PointColoring::kIntensity: out[n] = turbo(intensity[n]); break;
    }
  }
  return out;
}

std::vector<Eigen::Vector3f> lidar_to_ego(const std::vector<Eigen::Vector3f>& xyz_lidar_m,
                                          const Transform& T_ego_from_lidar, const Transform& T_ego_from_rig) {
  const Eigen::Isometry3f T = (T_ego_from_rig * T_ego_from_lidar).cast<float>();
  std::vector<Eigen::Vector3f> out(xyz_lidar_m.size());
  for (size_t n = 0; n < out.size(); ++n) out[n] = T * xyz_lidar_m[n];
  return out;
}

size_t draw_points_in_image(cv::Mat& img, const CameraModel& model, const Transform& T_ego_from_cam,
                            const Transform& T_ego_from_rig, const std::vector<Eigen::Vector3f>& xyz_ego_m,
                            const std::vector<Rgb>* colors, double max_depth_m, int radius_px) {
  if (colors && colors->size() != xyz_ego_m.size())
    throw std::invalid_argument("draw_points_in_image: one colour per point");
  const Transform T_cam_from_ego = (T_ego_from_rig * T_ego_from_cam).inverse();
  struct Hit {
    double depth;
    Eigen::Vector2d uv;
    size_t idx;
  };
  std::vector<Hit> hits;
  for (size_t n = 0; n < xyz_ego_m.size(); ++n) {
    const Eigen::Vector3d pc = T_cam_from_ego * xyz_ego_m[n].cast<double>();
    Eigen::Vector2d uv;
    if (model.project(pc, &uv, true)) hits.push_back({pc.z(), uv, n});
  }
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.depth > b.depth; });
  // Images may be smaller than the calibration (previews): scale pixel positions to the image.
  const double sx = double(img.cols) / model.width, sy = double(img.rows) / model.height;
  for (const Hit& h : hits) {
    const Rgb c = colors ? (*colors)[h.idx] : turbo(h.depth / max_depth_m);
    // Pixel centres: (u + 0.5) * s - 0.5 maps the centre convention across the resize.
    const cv::Point p(int(std::lround((h.uv.x() + 0.5) * sx - 0.5)), int(std::lround((h.uv.y() + 0.5) * sy - 0.5)));
    cv::circle(img, p, radius_px, bgr(c), cv::FILLED, cv::LINE_8);
  }
  return hits.size();
}

}  // namespace hocc::render
