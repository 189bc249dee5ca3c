#include "core/rig.h"

#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "core/config.h"
#include "core/error.h"
#include "core/names.h"

namespace hocc {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Reads {translation_m: [x,y,z], rpy_deg: [r,p,y]} (a sensor BODY frame: x forward, y left, z up)
// or {translation_m, quaternion_wxyz: [w,x,y,z]} / {matrix: [16 numbers]} (the sensor's own frame).
Transform read_pose(const ConfigNode& n, bool is_camera) {
  const auto t = n.get<std::vector<double>>("translation_m", {0, 0, 0});
  if (t.size() != 3) n.fail_key("translation_m", "expected [x, y, z] in metres");
  const Eigen::Vector3d tv(t[0], t[1], t[2]);
  if (!tv.allFinite()) n.fail_key("translation_m", "holds NaN or Inf");
  Transform T;
  const int forms = n.has("rpy_deg") + n.has("quaternion_wxyz") + n.has("matrix");
  if (forms > 1) n.fail("give one of rpy_deg, quaternion_wxyz, matrix");
  if (n.has("matrix")) {
    T = from_row_major(n.get<std::vector<double>>("matrix"), n.where("matrix"));
  } else if (n.has("quaternion_wxyz")) {
    const auto q = n.get<std::vector<double>>("quaternion_wxyz");
    if (q.size() != 4) n.fail_key("quaternion_wxyz", "expected [w, x, y, z]");
    const Eigen::Vector4d qv(q[0], q[1], q[2], q[3]);
    if (!qv.allFinite() || qv.norm() < 1e-9) n.fail_key("quaternion_wxyz", "must be a finite non-zero quaternion");
    T = make_transform(tv, qv);
  } else {
    const auto r = n.get<std::vector<double>>("rpy_deg", {0, 0, 0});
    if (r.size() != 3) n.fail_key("rpy_deg", "expected [roll, pitch, yaw] in degrees");
    T = make_transform_rpy(tv, r[0] * kDeg, r[1] * kDeg, r[2] * kDeg);
    // rpy describes the body frame (x forward); a camera's optical frame is derived from it.
    if (is_camera) T = T * body_from_optical();
  }
  n.finish();
  return T;
}

void write_pose(std::ostream& o, const std::string& indent, const std::string& key, const Transform& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector4d q = quaternion_wxyz(T);
  o << indent << key << ":\n"
    << indent << "  translation_m: [" << t.x() << ", " << t.y() << ", " << t.z() << "]\n"
    << indent << "  quaternion_wxyz: [" << q[0] << ", " << q[1] << ", " << q[2] << ", " << q[3] << "]\n";
}
}  // namespace

Transform body_from_optical() {
  Transform T = Transform::Identity();
  // Columns: optical x (right) = -body y, optical y (down) = -body z, optical z (forward) = body x.
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return T;
}

int LidarSensor::num_azimuths() const { return static_cast<int>(std::lround(360.0 / azimuth_step_deg)); }

const CameraSensor& Rig::camera(const std::string& n) const {
  for (const auto& c : cameras)
    if (c.name == n) return c;
  throw InputError("rig '" + name + "': no camera named '" + n + "'");
}

Rig Rig::from_config(const ConfigNode& node) {
  Rig rig;
  rig.name = node.get<std::string>("name");
  std::set<std::string> names;
  for (const auto& c : node.list("cameras")) {
    CameraSensor s;
    s.name = c.get<std::string>("name");
    if (!names.insert(s.name).second) c.fail_key("name", "camera name '" + s.name + "' is used twice");
    if (!is_safe_name(s.name))  // image files are named after cameras
      c.fail_key("name", "camera name '" + s.name + "': expected " + kSafeNameRule);
    // Pose first so that the camera model reader does not see its keys; the model reads the rest.
    s.T_ego_from_cam = read_pose(c.child("T_ego_from_cam"), true);
    s.model = CameraModel::from_config(c);
    c.finish();
    rig.cameras.push_back(std::move(s));
  }
  if (rig.cameras.empty()) node.fail_key("cameras", "a rig needs at least one camera");
  const ConfigNode l = node.child("lidar");
  LidarSensor& L = rig.lidar;
  L.name = l.get<std::string>("name", "lidar");
  if (l.has("elevations_deg")) {
    if (l.has("beams_deg")) l.fail("give either elevations_deg or beams_deg");
    L.elevations_deg = l.get<std::vector<double>>("elevations_deg");
  } else {
    const ConfigNode b = l.child("beams_deg");
    const double lo = b.get<double>("min"), hi = b.get<double>("max");
    const int n = b.get<int>("count");
    if (n < 1 || !(hi > lo)) b.fail("expected count >= 1 and max > min");
    for (int i = 0; i < n; ++i) L.elevations_deg.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
    b.finish();
  }
  for (size_t i = 0; i < L.elevations_deg.size(); ++i) {
    const double e = L.elevations_deg[i];
    if (!(e > -90 && e < 90)) l.fail_key("elevations_deg", "elevations must be in (-90, 90) degrees");
    if (i && !(e > L.elevations_deg[i - 1])) l.fail_key("elevations_deg", "elevations must be strictly ascending");
  }
  if (L.elevations_deg.empty()) l.fail_key("elevations_deg", "a LiDAR needs at least one beam");
  L.azimuth_step_deg = l.get<double>("azimuth_step_deg", 0.2);
  L.min_range_m = l.get<double>("min_range_m", 0.1);
  L.max_range_m = l.get<double>("max_range_m", 40.0);
  L.rate_hz = l.get<double>("rate_hz", 10.0);
  L.range_noise_m = l.get<double>("range_noise_m", 0.02);
  if (!(L.azimuth_step_deg > 0 && L.azimuth_step_deg <= 10)) l.fail_key("azimuth_step_deg", "expected (0, 10] degrees");
  if (!(L.min_range_m >= 0 && L.max_range_m > L.min_range_m))
    l.fail_key("max_range_m", "expected 0 <= min_range_m < max_range_m");
  if (!(L.rate_hz > 0)) l.fail_key("rate_hz", "expected a positive rate");
  if (!(L.range_noise_m >= 0)) l.fail_key("range_noise_m", "expected >= 0");
  L.T_ego_from_lidar = read_pose(l.child("T_ego_from_lidar"), false);
  l.finish();
  node.finish();
  return rig;
}

Rig Rig::load(const std::filesystem::path& p) { return from_config(ConfigNode::load_file(p)); }

std::string Rig::to_yaml() const {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "# Rig calibration written by hocc (explicit intrinsics; optical-frame extrinsics).\n";
  o << "name: " << name << "\ncameras:\n";
  for (const auto& c : cameras) {
    const CameraModel& m = c.model;
    o << "  - name: " << c.name << "\n    model: " << CameraModel::type_name(m.type) << "\n    width: " << m.width
      << "\n    height: " << m.height << "\n    fx: " << m.fx << "\n    fy: " << m.fy << "\n    cx: " << m.cx
      << "\n    cy: " << m.cy << "\n";
    const int nd = m.type == CameraModel::Type::kRational ? 8 : m.type == CameraModel::Type::kKannalaBrandt ? 4 : 0;
    if (nd) {
      o << "    distortion: [";
      for (int i = 0; i < nd; ++i) o << (i ? ", " : "") << m.dist[i];
      o << "]\n";
    }
    write_pose(o, "    ", "T_ego_from_cam", c.T_ego_from_cam);
  }
  o << "lidar:\n  name: " << lidar.name << "\n  elevations_deg: [";
  for (size_t i = 0; i < lidar.elevations_deg.size(); ++i) o << (i ? ", " : "") << lidar.elevations_deg[i];
  o << "]\n  azimuth_step_deg: " << lidar.azimuth_step_deg << "\n  min_range_m: " << lidar.min_range_m
    << "\n  max_range_m: " << lidar.max_range_m << "\n  rate_hz: " << lidar.rate_hz
    << "\n  range_noise_m: " << lidar.range_noise_m << "\n";
  write_pose(o, "  ", "T_ego_from_lidar", lidar.T_ego_from_lidar);
  return o.str();
}

}  // namespace hocc
