// The occupancy grid: an axis-aligned box in the ego frame cut into cubic voxels.
//
// Frame: ego (x forward, y left, z up, metres; see transform.h). Voxel (i, j, k) spans
//   x in [min.x + i*voxel, min.x + (i+1)*voxel), likewise y with j and z with k,
// and its centre is min + (idx + 0.5) * voxel.
// Storage is x-major like Occ3D's `semantics[X][Y][Z]`: the flat index of (i, j, k) is
//   (i * dims.y + j) * dims.z + k,
// so z varies fastest. Every array of per-voxel values in hocc (ground truth, predictions,
// masks, logits written to disk) uses this order.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

namespace hocc {

class ConfigNode;

struct GridSpec {
  Eigen::Vector3d min_m{-10.0, -10.0, -1.5};  ///< lower corner, ego frame, metres
  Eigen::Vector3d max_m{10.0, 10.0, 0.9};     ///< upper corner, ego frame, metres
  double voxel_m = 0.1;                       ///< edge length of a voxel, metres
  Eigen::Vector3i dims{200, 200, 24};         ///< voxels along x, y, z

  /// The report's humanoid grid: x, y in [-10, 10), z in [-1.5, 0.9), 0.1 m, 200 x 200 x 24.
  static GridSpec humanoid();
  /// Occ3D-nuScenes: [-40, -40, -1] .. [40, 40, 5.4], 0.4 m, 200 x 200 x 16.
  static GridSpec occ3d();
  /// Reads {range_m: [xmin, ymin, zmin, xmax, ymax, zmax], voxel_m: v} (dims derived) and checks
  /// that the range is a whole number of voxels on every axis.
  static GridSpec from_config(const ConfigNode& node);
  /// Builds from range and voxel; throws InputError (naming `where`) if inconsistent.
  static GridSpec from_range(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m, double voxel_m,
                             const std::string& where = "grid");

  size_t num_voxels() const { return size_t(dims.x()) * dims.y() * dims.z(); }
  /// Flat x-major index of voxel (i, j, k); no bounds check.
  size_t flat(int i, int j, int k) const { return (size_t(i) * dims.y() + j) * dims.z() + k; }
  bool contains_index(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims.x() && j < dims.y() && k < dims.z();
  }
  /// Voxel holding an ego-frame point (floor of (p - min) / voxel); nullopt outside the grid.
  std::optional<Eigen::Vector3i> voxel_of(const Eigen::Vector3d& p_ego_m) const;
  /// Centre of voxel (i, j, k) in the ego frame, metres.
  Eigen::Vector3d center(int i, int j, int k) const {
    return min_m + (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * voxel_m;
  }
  /// The grid's shape as used for arrays: {X, Y, Z}.
  std::string describe() const;
  bool operator==(const GridSpec& o) const;
  bool operator!=(const GridSpec& o) const { return !(*this == o); }
};

}  // namespace hocc
