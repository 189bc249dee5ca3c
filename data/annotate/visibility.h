// Occ3D-style visibility masks by 3D DDA (Amanatides & Woo) through the occupancy grid.
//
//   mask_lidar:  voxels observed by the frame's LiDAR: every voxel a ray from the sensor origin
//                (at the point's capture time) to its return passes through, the return's voxel
//                included. Rays are clipped to the grid; a return outside the grid still marks
//                the free space it crossed inside.
//   mask_camera: voxels visible from at least one camera: rays from the camera centre along the
//                camera model's pixel rays (RayTable) are walked until the first occupied voxel
//                (marked: it is seen) or until they leave the grid (all free voxels walked are
//                seen). Occupied = semantics != free id (the ignore id counts as occupied: such
//                voxels hold points of unknown class). A ray whose pixel sees the robot's own
//                body (the frame's self-mask) observes nothing and marks no voxel.
// All positions are in the grid's ego frame, metres.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/grid.h"
#include "core/transform.h"

namespace hocc::annotate {

/// Walks the voxels of the grid met by the ray o + t d for t in [0, t_end], in order, calling
/// visit(flat_index) for each; stops early when visit returns false. `d` need not be unit.
template <class Visit>
inline void traverse(const GridSpec& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end,
                     Visit&& visit) {
  double t0 = 0, t1 = t_end;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < g.min_m[k] || o[k] >= g.max_m[k]) return;
    } else {
      double ta = (g.min_m[k] - o[k]) / d[k], tb = (g.max_m[k] - o[k]) / d[k];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
  }
  if (!(t0 <= t1)) return;
  const Eigen::Vector3d p = o + t0 * d;
  int idx[3], step[3];
  double tmax[3], tdelta[3];
  for (int k = 0; k < 3; ++k) {
    idx[k] = std::clamp(int(std::floor((p[k] - g.min_m[k]) / g.voxel_m)), 0, g.dims[k] - 1);
    if (d[k] > 1e-15) {
      step[k] = 1;
      tmax[k] = (g.min_m[k] + (idx[k] + 1) * g.voxel_m - o[k]) / d[k];
      tdelta[k] = g.voxel_m / d[k];
    } else if (d[k] < -1e-15) {
      step[k] = -1;
      tmax[k] = (g.min_m[k] + idx[k] * g.voxel_m - o[k]) / d[k];
      tdelta[k] = -g.voxel_m / d[k];
    } else {
      step[k] = 0;
      tmax[k] = tdelta[k] = INFINITY;
    }
  }
  const size_t sy = size_t(g.dims.z()), sx = size_t(g.dims.y()) * g.dims.z();
  size_t flat = idx[0] * sx + idx[1] * sy + idx[2];
  const ptrdiff_t fstep[3] = {step[0] * ptrdiff_t(sx), step[1] * ptrdiff_t(sy), step[2]};
  while (true) {
    if (!visit(flat)) return;
    const int a = tmax[0] < tmax[1] ? (tmax[0] < tmax[2] ? 0 : 2) : (tmax[1] < tmax[2] ? 1 : 2);
    if (tmax[a] > t1) return;
    idx[a] += step[a];
    if (idx[a] < 0 || idx[a] >= g.dims[a]) return;
    flat += fstep[a];
    tmax[a] += tdelta[a];
  }
}

/// Sets mask[v] = 1 for every voxel on the segments origins[i] -> ends[i] (ego frame, metres).
/// `origins` holds one origin per end, or a single origin shared by all. `mask` must have
/// grid.num_voxels() entries (it is not cleared).
void mark_lidar_rays(const GridSpec& grid, const std::vector<Eigen::Vector3f>& origins_ego_m,
                     const std::vector<Eigen::Vector3f>& ends_ego_m, std::vector<uint8_t>* mask);

/// Sets mask[v] = 1 for the voxels seen along every valid ray of `rays` (camera frame unit rays)
/// from a camera with pose T_ego_from_cam (OpenCV optical frame -> ego), walking through
/// `semantics` (x-major) until the first voxel != free_id, which is marked too. Returns the
/// number of rays cast.
size_t mark_camera_visible(const GridSpec& grid, const std::vector<uint8_t>& semantics, uint8_t free_id,
                           const Transform& T_ego_from_cam, const RayTable& rays, std::vector<uint8_t>* mask);

/// A reduced ray table: the camera model at 1/stride of its resolution (same field of view and
/// lens), so one ray per stride x stride pixel block. stride >= 1.
RayTable reduced_ray_table(const CameraModel& cam, int stride);

/// Full-resolution pixel (v * cam.width + u) that each ray of `rays` (a reduced_ray_table of
/// `cam`) goes through, -1 for invalid rays: where the ray's self-mask value is read.
std::vector<int32_t> ray_pixels(const CameraModel& cam, const RayTable& rays);
/// `rays` with every ray whose pixel (ray_pixels) is set in `self_mask` (CV_8UC1, cam's size)
/// made invalid; an empty self_mask returns `rays` unchanged.
RayTable without_self_pixels(const RayTable& rays, const std::vector<int32_t>& pixels, const cv::Mat& self_mask);

}  // namespace hocc::annotate
