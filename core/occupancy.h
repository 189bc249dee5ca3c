// Per-frame occupancy arrays and their Occ3D-style file, labels.npz.
//
// labels.npz holds `semantics` (uint8 [X, Y, Z], class ids of the class set, free = its free id,
// 255 = ignore), `mask_lidar` and `mask_camera` (bool [X, Y, Z]), all in the grid's x-major order
// (grid.h), and optionally `ray_origins` (float64 [T, 3], ego frame, metres) used by rayIoU
// instead of origins derived from poses, and `instances` (int32 [X, Y, Z], the object id of each
// voxel of a thing class, 0 = none; what RayPQ reads). Predictions use the same file with
// `semantics` (and optionally `instances`).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/grid.h"

namespace hocc {

struct OccupancyFrame {
  Eigen::Vector3i dims{0, 0, 0};
  std::vector<uint8_t> semantics;            ///< X*Y*Z class ids, x-major
  std::vector<uint8_t> mask_lidar;           ///< 0/1, empty when absent
  std::vector<uint8_t> mask_camera;          ///< 0/1, empty when absent
  std::vector<Eigen::Vector3d> ray_origins;  ///< empty when absent
  std::vector<int32_t> instances;            ///< X*Y*Z object ids (>= 0, 0 = none), x-major; empty when absent

  size_t size() const { return semantics.size(); }
  /// All-free frame with both masks set to 0.
  static OccupancyFrame empty(const GridSpec& grid, uint8_t free_id);
};

/// Reads labels.npz (or a prediction .npz). When `expected_dims` is given, a `semantics` of
/// another shape is an InputError naming the file and the two shapes. Masks are optional when
/// `require_masks` is false.
OccupancyFrame read_occupancy(const std::filesystem::path& path, const std::optional<Eigen::Vector3i>& expected_dims,
                              bool require_masks);
/// Writes labels.npz atomically (deflate), with masks, ray_origins and instances only when non-empty.
void write_occupancy(const std::filesystem::path& path, const OccupancyFrame& occ);

}  // namespace hocc
