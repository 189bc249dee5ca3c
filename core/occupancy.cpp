#include "core/occupancy.h"

#include <algorithm>

#include "core/npz.h"

namespace hocc {

OccupancyFrame OccupancyFrame::empty(const GridSpec& g, uint8_t free_id) {
  OccupancyFrame o;
  o.dims = g.dims;
  o.semantics.assign(g.num_voxels(), free_id);
  o.mask_lidar.assign(g.num_voxels(), 0);
  o.mask_camera.assign(g.num_voxels(), 0);
  return o;
}

namespace {
std::vector<uint8_t> as_bool_bytes(const NpyArray& a, const std::string& where, const std::string& key) {
  if (a.dtype != DType::kBool && a.dtype != DType::kU8)
    throw InputError(where + ": array '" + key + "' has dtype " + dtype_descr(a.dtype) + ", expected bool or uint8");
  std::vector<uint8_t> out(a.bytes.begin(), a.bytes.end());
  for (auto& v : out) v = v ? 1 : 0;
  return out;
}
}  // namespace

OccupancyFrame read_occupancy(const std::filesystem::path& path, const std::optional<Eigen::Vector3i>& expected,
                              bool require_masks) {
  const std::string where = path.string();
  const Npz z = read_npz(path);
  OccupancyFrame o;
  auto it = z.find("semantics");
  if (it == z.end()) throw InputError(where + ": missing array 'semantics'");
  const NpyArray& s = it->second;
  if (s.dtype != DType::kU8)
    throw InputError(where + ": 'semantics' has dtype " + dtype_descr(s.dtype) + ", expected |u1 (uint8)");
  if (s.shape.size() != 3)
    throw InputError(where + ": 'semantics' has shape " + s.shape_string() + ", expected (X, Y, Z)");
  o.dims = Eigen::Vector3i(int(s.shape[0]), int(s.shape[1]), int(s.shape[2]));
  if (expected && o.dims != *expected)
    throw InputError(where + ": 'semantics' has shape " + s.shape_string() + ", expected (" +
                     std::to_string(expected->x()) + ", " + std::to_string(expected->y()) + ", " +
                     std::to_string(expected->z()) + ")");
  o.semantics = s.bytes;
  for (const char* key : {"mask_lidar", "mask_camera"}) {
    auto m = z.find(key);
    if (m == z.end()) {
      if (require_masks) throw InputError(where + ": missing array '" + std::string(key) + "'");
      continue;
    }
    if (m->second.shape != s.shape)
      throw InputError(where + ": '" + key + "' has shape " + m->second.shape_string() + ", expected " +
                       s.shape_string());
    (std::string(key) == "mask_lidar" ? o.mask_lidar : o.mask_camera) = as_bool_bytes(m->second, where, key);
  }
  auto r = z.find("ray_origins");
  if (r != z.end()) {
    if (r->second.shape.size() != 2 || r->second.shape[1] != 3 || r->second.shape[0] < 1)
      throw InputError(where + ": 'ray_origins' has shape " + r->second.shape_string() + ", expected (T, 3)");
    const auto v = r->second.to_vector<double>();
    for (size_t i = 0; i < v.size(); i += 3) {
      o.ray_origins.emplace_back(v[i], v[i + 1], v[i + 2]);
      if (!o.ray_origins.back().allFinite()) throw InputError(where + ": 'ray_origins' holds NaN or Inf");
    }
  }
  auto in = z.find("instances");
  if (in != z.end()) {
    if (in->second.dtype != DType::kI32)
      throw InputError(where + ": 'instances' has dtype " + dtype_descr(in->second.dtype) + ", expected <i4 (int32)");
    if (in->second.shape != s.shape)
      throw InputError(where + ": 'instances' has shape " + in->second.shape_string() + ", expected " +
                       s.shape_string());
    const int32_t* v = in->second.data<int32_t>();
    o.instances.assign(v, v + in->second.num_elements());
    if (std::any_of(o.instances.begin(), o.instances.end(), [](int32_t x) { return x < 0; }))
      throw InputError(where + ": 'instances' holds a negative id (0 = none, objects > 0)");
  }
  return o;
}

void write_occupancy(const std::filesystem::path& path, const OccupancyFrame& o) {
  const std::vector<size_t> shape{size_t(o.dims.x()), size_t(o.dims.y()), size_t(o.dims.z())};
  Npz z;
  NpyArray s = NpyArray::zeros<uint8_t>(shape);
  if (s.bytes.size() != o.semantics.size()) throw std::invalid_argument("write_occupancy: semantics size != dims");
  s.bytes = o.semantics;
  z["semantics"] = std::move(s);
  auto add_mask = [&](const char* key, const std::vector<uint8_t>& m) {
    if (m.empty()) return;
    NpyArray a = NpyArray::zeros<bool>(shape);
    if (a.bytes.size() != m.size()) throw std::invalid_argument("write_occupancy: mask size != dims");
    for (size_t i = 0; i < m.size(); ++i) a.bytes[i] = m[i] ? 1 : 0;
    z[key] = std::move(a);
  };
  add_mask("mask_lidar", o.mask_lidar);
  add_mask("mask_camera", o.mask_camera);
  if (!o.ray_origins.empty()) {
    std::vector<double> v;
    for (const auto& p : o.ray_origins) v.insert(v.end(), {p.x(), p.y(), p.z()});
    z["ray_origins"] = NpyArray::from<double>(v, {o.ray_origins.size(), 3});
  }
  if (!o.instances.empty()) {
    if (o.instances.size() != o.semantics.size())
      throw std::invalid_argument("write_occupancy: instances size != dims");
    z["instances"] = NpyArray::from<int32_t>(o.instances, shape);
  }
  write_npz(path, z, true);
}

}  // namespace hocc
