#include "core/grid.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/config.h"

namespace hocc {

GridSpec GridSpec::humanoid() { return GridSpec{}; }

GridSpec GridSpec::occ3d() { return from_range({-40, -40, -1.0}, {40, 40, 5.4}, 0.4, "occ3d grid"); }

namespace {
constexpr int kMaxAxisVoxels = 4096;
constexpr int64_t kMaxVoxels = int64_t(1) << 28;
}  // namespace

GridSpec GridSpec::from_range(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m, double voxel_m,
                              const std::string& where) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) throw InputError(where + ": voxel_m must be a positive number");
  GridSpec g;
  g.min_m = min_m;
  g.max_m = max_m;
  g.voxel_m = voxel_m;
  for (int a = 0; a < 3; ++a) {
    const double n = (max_m[a] - min_m[a]) / voxel_m;
    const double r = std::round(n);
    // An infinite bound (`.inf` in YAML, found by libFuzzer) is no whole number of voxels either.
    if (!std::isfinite(n) || !(max_m[a] > min_m[a]) || std::abs(n - r) > 1e-6 * std::max(1.0, r))
      throw InputError(where + ": range along axis " + "xyz"[a] + " [" + std::to_string(min_m[a]) + ", " +
                       std::to_string(max_m[a]) + "] is not a positive whole number of " + std::to_string(voxel_m) +
                       " m voxels");
    // Bounded up front: a typo in voxel_m would otherwise be accepted here and fail (or take all
    // memory) only in the stage that allocates the grid.
    if (r > kMaxAxisVoxels) {
      // Printed as a double: a count past int64 (found by libFuzzer) must not be cast to one.
      char count[32];
      std::snprintf(count, sizeof count, r < 1e12 ? "%.0f" : "%.3g", r);
      throw InputError(where + ": " + count + " voxels along axis " + "xyz"[a] + " (at most " +
                       std::to_string(kMaxAxisVoxels) + "; is voxel_m in metres?)");
    }
    g.dims[a] = static_cast<int>(r);
  }
  if (int64_t(g.dims[0]) * g.dims[1] * g.dims[2] > kMaxVoxels)
    throw InputError(where + ": a grid of " + std::to_string(g.dims[0]) + " x " + std::to_string(g.dims[1]) + " x " +
                     std::to_string(g.dims[2]) + " voxels is more than " + std::to_string(kMaxVoxels) + " voxels");
  return g;
}

GridSpec GridSpec::from_config(const ConfigNode& node) {
  const auto range = node.get<std::vector<double>>("range_m");
  if (range.size() != 6) node.fail_key("range_m", "expected 6 numbers [xmin, ymin, zmin, xmax, ymax, zmax]");
  const double v = node.get<double>("voxel_m");
  GridSpec g = from_range({range[0], range[1], range[2]}, {range[3], range[4], range[5]}, v, node.where());
  if (node.has("dims")) {
    const auto d = node.get<std::vector<int>>("dims");
    if (d.size() != 3 || d[0] != g.dims.x() || d[1] != g.dims.y() || d[2] != g.dims.z())
      node.fail_key("dims", "does not match range_m / voxel_m (expected [" + std::to_string(g.dims.x()) + ", " +
                                std::to_string(g.dims.y()) + ", " + std::to_string(g.dims.z()) + "])");
  }
  node.finish();
  return g;
}

std::optional<Eigen::Vector3i> GridSpec::voxel_of(const Eigen::Vector3d& p) const {
  Eigen::Vector3i v;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - min_m[a]) / voxel_m);
    if (!(f >= 0 && f < dims[a])) return std::nullopt;
    v[a] = static_cast<int>(f);
  }
  return v;
}

std::string GridSpec::describe() const {
  std::ostringstream s;
  s << dims.x() << " x " << dims.y() << " x " << dims.z() << " voxels of " << voxel_m << " m over [" << min_m.x()
    << ", " << max_m.x() << "] x [" << min_m.y() << ", " << max_m.y() << "] x [" << min_m.z() << ", " << max_m.z()
    << "] m";
  return s.str();
}

bool GridSpec::operator==(const GridSpec& o) const {
  return dims == o.dims && std::abs(voxel_m - o.voxel_m) < 1e-9 && (min_m - o.min_m).norm() < 1e-9 &&
         (max_m - o.max_m).norm() < 1e-9;
}

}  // namespace hocc
