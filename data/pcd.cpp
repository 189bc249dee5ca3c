// PCD IO through PCL's generic PCLPointCloud2, so that files with any subset and order of fields
// (ASCII, binary or binary_compressed, as recorded datasets have them) read the same way.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "data/dataset.h"
#include "data/pcd_header.h"

namespace fs = std::filesystem;

namespace hocc {

namespace {

struct FieldSpec {
  const char* name;
  uint8_t datatype;
  uint32_t offset;
};
// Point layout written by hocc: 28 bytes per point.
constexpr FieldSpec kFields[] = {
    {"x", pcl::PCLPointField::FLOAT32, 0},     {"y", pcl::PCLPointField::FLOAT32, 4},
    {"z", pcl::PCLPointField::FLOAT32, 8},     {"intensity", pcl::PCLPointField::FLOAT32, 12},
    {"ring", pcl::PCLPointField::UINT16, 16},  {"label", pcl::PCLPointField::UINT8, 18},
    {"time", pcl::PCLPointField::FLOAT32, 20}, {"instance", pcl::PCLPointField::INT32, 24},
};
constexpr uint32_t kPointStep = 28;

// One field value from unaligned bytes, in host byte order (as PCL writes binary PCD).
template <typename T>
double load_as(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return double(v);
}

double read_value(const uint8_t* p, uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::INT8: return load_as<int8_t>(p);
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: return load_as<int16_t>(p);
    case pcl::PCLPointField::UINT16: return load_as<uint16_t>(p);
    case pcl::PCLPointField::INT32: return load_as<int32_t>(p);
    case pcl::PCLPointField::UINT32: return load_as<uint32_t>(p);
    case pcl::PCLPointField::FLOAT32: return load_as<float>(p);
    case pcl::PCLPointField::FLOAT64: return load_as<double>(p);
    default: return 0;
  }
}

}  // namespace

LidarSweep read_pcd(const fs::path& path) {
  const std::string where = path.string();
  if (!fs::exists(path)) throw InputError(where + ": file not found");
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(where + ": cannot be opened");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    check_pcd(bytes, where);  // PCL trusts the header; a corrupt one must not reach it
  }
  // Our error names the file and field; PCL's own console lines would only come before it.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 cloud;
  pcl::PCDReader reader;
  if (reader.read(where, cloud) < 0) throw InputError(where + ": not a readable PCD file (truncated or corrupt?)");
  const pcl::PCLPointField* f[8] = {};
  for (const auto& fld : cloud.fields)
    for (int k = 0; k < 8; ++k)
      if (fld.name == kFields[k].name) f[k] = &fld;
  for (int k = 0; k < 3; ++k)
    if (!f[k]) throw InputError(where + ": PCD has no field '" + kFields[k].name + "'");
  const size_t n = size_t(cloud.width) * cloud.height;
  if (cloud.data.size() < n * cloud.point_step) throw InputError(where + ": PCD data is truncated");
  LidarSweep s;
  s.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = cloud.data.data() + i * cloud.point_step;
    auto get = [&](int k) { return f[k] ? read_value(p + f[k]->offset, f[k]->datatype) : 0.0; };
    // ring, label and instance may be stored wider than the sweep holds them (a U2 label, an F4
    // ring): a value outside the sweep's type is an error, not a wrapped (undefined) cast.
    auto integer = [&](int k, double lo, double hi) {
      const double v = get(k);
      if (!(v >= lo && v <= hi)) {
        std::ostringstream m;
        m.precision(12);
        m << where << ": point " << i << " has " << kFields[k].name << " " << v << " (expected " << lo << " to " << hi
          << ")";
        throw InputError(m.str());
      }
      return v;
    };
    s.push_back(Eigen::Vector3f(float(get(0)), float(get(1)), float(get(2))), float(get(3)),
                uint16_t(integer(4, 0, 65535)), float(get(6)), uint8_t(integer(5, 0, 255)),
                int32_t(integer(7, -2147483648.0, 2147483647.0)));
    if (!s.xyz_m.back().allFinite())
      throw InputError(where + ": point " + std::to_string(i) + " has a NaN or Inf coordinate");
  }
  return s;
}

void write_pcd(const fs::path& path, const LidarSweep& s) {
  pcl::PCLPointCloud2 cloud;
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(s.size());
  cloud.is_dense = true;
  cloud.is_bigendian = false;
  cloud.point_step = kPointStep;
  cloud.row_step = kPointStep * cloud.width;
  for (const auto& fs_ : kFields) {
    pcl::PCLPointField fld;
    fld.name = fs_.name;
    fld.offset = fs_.offset;
    fld.datatype = fs_.datatype;
    fld.count = 1;
    cloud.fields.push_back(fld);
  }
  cloud.data.assign(size_t(cloud.row_step), 0);
  for (size_t i = 0; i < s.size(); ++i) {
    uint8_t* p = cloud.data.data() + i * kPointStep;
    std::memcpy(p + 0, s.xyz_m[i].data(), 12);
    std::memcpy(p + 12, &s.intensity[i], 4);
    std::memcpy(p + 16, &s.ring[i], 2);
    std::memcpy(p + 18, &s.label[i], 1);
    std::memcpy(p + 20, &s.time_s[i], 4);
    std::memcpy(p + 24, &s.instance[i], 4);
  }
  if (s.size() == 0) {
    // PCL refuses to write an empty binary cloud; an empty sweep is still a valid frame.
    write_file_atomically(path,
                          "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring label "
                          "time instance\nSIZE 4 4 4 4 2 1 4 4\nTYPE F F F F U U F I\nCOUNT 1 1 1 1 1 1 1 1\nWIDTH "
                          "0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA binary\n");
    return;
  }
  // LZF-compressed binary: about half the size of plain binary, read by PCL and Open3D alike. Into
  // memory, then written like every other file: PCL's file writer maps the file into memory, and a
  // full disk then kills the process with SIGBUS instead of failing a write.
  std::ostringstream bytes(std::ios::binary);
  if (pcl::PCDWriter().writeBinaryCompressed(bytes, cloud) != 0)
    throw InputError(path.string() + ": writing PCD failed");
  write_file_atomically(path, bytes.str());
}

}  // namespace hocc
