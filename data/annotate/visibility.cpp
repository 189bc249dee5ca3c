#include "data/annotate/visibility.h"

#include <stdexcept>

namespace hocc::annotate {

void mark_lidar_rays(const GridSpec& grid, const std::vector<Eigen::Vector3f>& origins,
                     const std::vector<Eigen::Vector3f>& ends, std::vector<uint8_t>* mask) {
  if (mask->size() != grid.num_voxels()) throw std::invalid_argument("mark_lidar_rays: mask size != grid");
  if (origins.size() != 1 && origins.size() != ends.size())
    throw std::invalid_argument("mark_lidar_rays: need one origin or one per end");
  uint8_t* m = mask->data();
  for (size_t i = 0; i < ends.size(); ++i) {
    const Eigen::Vector3d o = origins[origins.size() == 1 ? 0 : i].cast<double>();
    const Eigen::Vector3d d = ends[i].cast<double>() - o;
    traverse(grid, o, d, 1.0, [m](size_t v) {
      m[v] = 1;
      return true;
    });
  }
}

size_t mark_camera_visible(const GridSpec& grid, const std::vector<uint8_t>& sem, uint8_t free_id,
                           const Transform& T_ego_from_cam, const RayTable& rays, std::vector<uint8_t>* mask) {
  if (mask->size() != grid.num_voxels() || sem.size() != grid.num_voxels())
    throw std::invalid_argument("mark_camera_visible: mask or semantics size != grid");
  const Eigen::Vector3d o = T_ego_from_cam.translation();
  const Eigen::Matrix3d R = T_ego_from_cam.linear();
  // Longest path inside the grid from anywhere: its diagonal plus the distance to it.
  const double t_end = (grid.max_m - grid.min_m).norm() + (o - 0.5 * (grid.min_m + grid.max_m)).norm();
  uint8_t* m = mask->data();
  const uint8_t* s = sem.data();
  size_t n = 0;
  for (size_t i = 0; i < rays.rays.size(); ++i) {
    if (!rays.valid[i]) continue;
    const Eigen::Vector3d d = R * rays.rays[i].cast<double>();
    traverse(grid, o, d, t_end, [m, s, free_id](size_t v) {
      m[v] = 1;
      return s[v] == free_id;
    });
    ++n;
  }
  return n;
}

RayTable reduced_ray_table(const CameraModel& cam, int stride) {
  if (stride < 1) throw std::invalid_argument("reduced_ray_table: stride must be >= 1");
  return RayTable::build(stride == 1 ? cam : cam.scaled(1.0 / stride));
}

std::vector<int32_t> ray_pixels(const CameraModel& cam, const RayTable& rays) {
  std::vector<int32_t> px(rays.rays.size(), -1);
  for (size_t i = 0; i < rays.rays.size(); ++i) {
    Eigen::Vector2d uv;
    if (!rays.valid[i] || !cam.project(rays.rays[i].cast<double>(), &uv, false)) continue;
    const int u = std::clamp(int(std::lround(uv.x())), 0, cam.width - 1);
    const int v = std::clamp(int(std::lround(uv.y())), 0, cam.height - 1);
    px[i] = v * cam.width + u;
  }
  return px;
}

RayTable without_self_pixels(const RayTable& rays, const std::vector<int32_t>& pixels, const cv::Mat& self_mask) {
  if (self_mask.empty()) return rays;
  if (self_mask.type() != CV_8UC1 || !self_mask.isContinuous() || pixels.size() != rays.rays.size())
    throw std::invalid_argument("without_self_pixels: expected a continuous CV_8UC1 mask and one pixel per ray");
  const size_t n = self_mask.total();
  RayTable out = rays;
  const uint8_t* m = self_mask.ptr<uint8_t>();
  for (size_t i = 0; i < pixels.size(); ++i)
    if (pixels[i] >= 0 && size_t(pixels[i]) < n && m[pixels[i]]) out.valid[i] = 0;
  return out;
}

}  // namespace hocc::annotate
