// Instances of a semantic prediction, for RayPQ when the prediction file has none: hocc's models
// predict classes only, and a panoptic metric needs segments. Each 6-connected component of the
// voxels of one thing class is one instance (voxels of two thing classes never join), the usual
// reading of a semantic occupancy grid as instances.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hocc::metrics {

/// Instance ids of `semantics` (dims.x * dims.y * dims.z class ids, x-major): the components of
/// the classes in `thing_ids` numbered 1, 2, ... in the x-major order of their first voxel; 0 for
/// every voxel of another class. Deterministic; linear in the number of voxels.
std::vector<int32_t> connected_instances(const uint8_t* semantics, const Eigen::Vector3i& dims,
                                         const std::vector<int>& thing_ids);

}  // namespace hocc::metrics
