// Meshes, primitive builders, dynamic object shapes and motion, boxes and surface sampling.
#include "data/sim/scene.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "data/dataset.h"

namespace hocc::sim {

namespace {

void push_tri(Mesh& m, int a, int b, int c, const Attr& at) {
  m.triangles.emplace_back(a, b, c);
  m.class_id.push_back(at.class_id);
  m.material.push_back(static_cast<uint8_t>(at.material));
  m.object.push_back(at.object);
  m.casts_shadow.push_back(at.casts_shadow ? 1 : 0);
}
}  // namespace

float material_reflectivity(Material m) {
  switch (m) {
    case Material::kPaint: return 0.75f;
    case Material::kWood: return 0.45f;
    case Material::kTiles: return 0.55f;
    case Material::kGlass: return 0.08f;
    case Material::kFabric: return 0.35f;
    case Material::kFoliage: return 0.5f;
    case Material::kMetal: return 0.85f;
    case Material::kPlastic: return 0.5f;
    case Material::kSkin: return 0.4f;
    case Material::kAsphalt: return 0.12f;
    case Material::kConcrete: return 0.4f;
    case Material::kGrass: return 0.45f;
    case Material::kBark: return 0.25f;
    case Material::kScreen: return 0.05f;
    case Material::kCeramic: return 0.7f;
    case Material::kCardboard: return 0.55f;
    case Material::kRubber: return 0.06f;
    case Material::kPaving: return 0.35f;
    default: return 0.3f;
  }
}

const char* material_name(Material m) {
  static const char* names[] = {"paint", "wood",    "tiles",   "glass",     "fabric",   "foliage",
                                "metal", "plastic", "skin",    "asphalt",   "concrete", "grass",
                                "bark",  "screen",  "ceramic", "cardboard", "rubber",   "paving"};
  const int i = static_cast<int>(m);
  return i < static_cast<int>(Material::kCount) ? names[i] : "?";
}

void Mesh::clear() { *this = Mesh(); }

void Mesh::append(const Mesh& m, const Transform& T) {
  const int base = static_cast<int>(vertices.size());
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (const auto& v : m.vertices) vertices.push_back(R * v + t);
  for (const auto& tr : m.triangles) triangles.push_back(tr.array() + base);
  class_id.insert(class_id.end(), m.class_id.begin(), m.class_id.end());
  material.insert(material.end(), m.material.begin(), m.material.end());
  object.insert(object.end(), m.object.begin(), m.object.end());
  casts_shadow.insert(casts_shadow.end(), m.casts_shadow.begin(), m.casts_shadow.end());
}

void add_box(Mesh& m, const Eigen::Vector3d& size, const Transform& T, const Attr& a) {
  const int base = static_cast<int>(m.vertices.size());
  const Eigen::Vector3d h = size / 2;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
    m.vertices.push_back((T * c).cast<float>());
  }
  // Faces, counter-clockwise seen from outside.
  static const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    push_tri(m, base + q[0], base + q[1], base + q[2], a);
    push_tri(m, base + q[0], base + q[2], base + q[3], a);
  }
}

void add_aabb(Mesh& m, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Attr& a) {
  const Eigen::Vector3d c = (lo + hi) / 2;
  add_box(m, (hi - lo).cwiseAbs(), translation(c.x(), c.y(), c.z()), a);
}

void add_cylinder(Mesh& m, double r, double h, const Transform& T, const Attr& a, int seg) {
  const int base = static_cast<int>(m.vertices.size());
  for (int i = 0; i < seg; ++i) {
    const double ang = 2 * kPi * i / seg;
    m.vertices.push_back((T * Eigen::Vector3d(r * std::cos(ang), r * std::sin(ang), 0)).cast<float>());
    m.vertices.push_back((T * Eigen::Vector3d(r * std::cos(ang), r * std::sin(ang), h)).cast<float>());
  }
  const int c0 = static_cast<int>(m.vertices.size());
  m.vertices.push_back((T * Eigen::Vector3d(0, 0, 0)).cast<float>());
  m.vertices.push_back((T * Eigen::Vector3d(0, 0, h)).cast<float>());
  for (int i = 0; i < seg; ++i) {
    const int j = (i + 1) % seg;
    const int b0 = base + 2 * i, t0 = b0 + 1, b1 = base + 2 * j, t1 = b1 + 1;
    push_tri(m, b0, b1, t1, a);
    push_tri(m, b0, t1, t0, a);
    push_tri(m, c0, b1, b0, a);
    push_tri(m, c0 + 1, t0, t1, a);
  }
}

void add_ellipsoid(Mesh& m, const Eigen::Vector3d& rad, const Transform& T, const Attr& a, int rings, int seg) {
  const int base = static_cast<int>(m.vertices.size());
  m.vertices.push_back((T * Eigen::Vector3d(0, 0, -rad.z())).cast<float>());
  for (int r = 1; r < rings; ++r) {
    const double phi = -kPi / 2 + kPi * r / rings;
    for (int s = 0; s < seg; ++s) {
      const double th = 2 * kPi * s / seg;
      const Eigen::Vector3d p(rad.x() * std::cos(phi) * std::cos(th), rad.y() * std::cos(phi) * std::sin(th),
                              rad.z() * std::sin(phi));
      m.vertices.push_back((T * p).cast<float>());
    }
  }
  const int top = static_cast<int>(m.vertices.size());
  m.vertices.push_back((T * Eigen::Vector3d(0, 0, rad.z())).cast<float>());
  auto idx = [&](int r, int s) { return base + 1 + (r - 1) * seg + (s % seg); };
  for (int s = 0; s < seg; ++s) {
    push_tri(m, base, idx(1, s + 1), idx(1, s), a);
    push_tri(m, top, idx(rings - 1, s), idx(rings - 1, s + 1), a);
    for (int r = 1; r < rings - 1; ++r) {
      push_tri(m, idx(r, s), idx(r, s + 1), idx(r + 1, s + 1), a);
      push_tri(m, idx(r, s), idx(r + 1, s + 1), idx(r + 1, s), a);
    }
  }
}

// ---------------------------------------------------------------- motion

double PathMotion::length() const {
  double L = 0;
  for (size_t i = 1; i < points.size(); ++i) L += (points[i] - points[i - 1]).norm();
  return L;
}

namespace {
Eigen::Vector2d point_at_arc(const std::vector<Eigen::Vector2d>& pts, double s) {
  if (s <= 0) return pts.front();
  for (size_t i = 1; i < pts.size(); ++i) {
    const double d = (pts[i] - pts[i - 1]).norm();
    if (s <= d && d > 0) return pts[i - 1] + (pts[i] - pts[i - 1]) * (s / d);
    s -= d;
  }
  return pts.back();
}
}  // namespace

void PathMotion::pose_at(double t, Eigen::Vector2d* xy, double* yaw) const {
  const double L = length();
  if (points.size() < 2 || L < 1e-6 || speed_mps <= 0) {
    *xy = points.empty() ? Eigen::Vector2d(0, 0) : points.front();
    *yaw = fixed_yaw_rad;
    return;
  }
  // Back and forth along the path: u in [0, 2L) unfolds to arc length s and direction.
  double u = std::fmod(start_s + speed_mps * t, 2 * L);
  if (u < 0) u += 2 * L;
  const bool forward = u < L;
  const double s = forward ? u : 2 * L - u;
  *xy = point_at_arc(points, s);
  // Heading from a 0.3 m chord so that corners turn smoothly instead of snapping.
  const double h = std::min(0.3, L / 4);
  const Eigen::Vector2d a = point_at_arc(points, std::max(0.0, s - h)), b = point_at_arc(points, std::min(L, s + h));
  Eigen::Vector2d d = forward ? Eigen::Vector2d(b - a) : Eigen::Vector2d(a - b);
  *yaw = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : fixed_yaw_rad;
}

// ---------------------------------------------------------------- dynamic shapes

namespace {

/// A limb hanging from `joint` (local frame), pitched by `pitch` about y (positive swings the
/// end backwards), as a box of cross-section w x d and length L.
Transform limb(const Transform& joint, double pitch, double L) {
  return joint * rot_y(pitch) * translation(0, 0, -L / 2);
}

void pedestrian_mesh(const SceneObject& o, double t, double walked_m, Mesh* m, uint8_t extra_class) {
  const double s = o.scale;
  Attr cloth{o.class_id, Material::kFabric, 0, true};
  Attr skin{o.class_id, Material::kSkin, 0, true};
  Attr legs{o.class_id, Material::kFabric, 0, true};
  // Gait: one stride (two steps) every 1.4 m; standing still keeps a slight idle sway.
  double phase = 2 * kPi * walked_m / (1.4 * s);
  double swing = 0.42, knee_amp = 0.5;
  if (o.posture != Posture::kWalking && o.posture != Posture::kCarrying) {
    phase = 0.15 * std::sin(0.7 * t);
    swing = 0.05;
    knee_amp = 0.05;
  }
  const double hip_z = 0.92 * s;
  double torso_pitch = 0, hip_extra = 0, knee_extra = 0, base_z = 0;
  if (o.posture == Posture::kSitting) {
    hip_extra = -kPi / 2;  // thighs forward, horizontal
    knee_extra = kPi / 2;  // shins down
    swing = 0.03;
    base_z = 0.47 - hip_z;  // hips on the seat (seat top at 0.47 m)
  } else if (o.posture == Posture::kBending) {
    torso_pitch = 1.0 + 0.15 * std::sin(0.9 * t);
    hip_extra = -0.2;
  }
  // A sitter's hips sit towards the chair back (chair centred on the local origin, facing +x).
  const Transform hip = translation(o.posture == Posture::kSitting ? -0.1 : 0.0, 0, hip_z + base_z);
  for (int side = 0; side < 2; ++side) {
    const double sy = side ? -1 : 1;
    const double a = swing * std::sin(phase + side * kPi);
    const double k = knee_extra + knee_amp * std::max(0.0, std::sin(phase + side * kPi + 1.2));
    const Transform hj = hip * translation(0, sy * 0.1 * s, 0);
    const double thigh = 0.46 * s, shin = 0.44 * s;
    const Transform th = limb(hj, -a + hip_extra, thigh);
    add_box(*m, Eigen::Vector3d(0.15, 0.14, thigh) * s, th, legs);
    const Transform knee = hj * rot_y(-a + hip_extra) * translation(0, 0, -thigh);
    add_box(*m, Eigen::Vector3d(0.12 * s, 0.12 * s, shin), limb(knee, k, shin), legs);
    const Transform ankle = knee * rot_y(k) * translation(0, 0, -shin);
    add_box(*m, Eigen::Vector3d(0.25, 0.1, 0.07) * s, ankle * rot_y(-(k - a + hip_extra)) * translation(0.06 * s, 0, 0),
            cloth);
  }
  // Torso, pitched forward about the hips when bending.
  const Transform torso_base = hip * rot_y(torso_pitch);
  const double torso_h = 0.55 * s;
  add_box(*m, Eigen::Vector3d(0.22 * s, 0.36 * s, torso_h), torso_base * translation(0, 0, torso_h / 2), cloth);
  add_ellipsoid(*m, Eigen::Vector3d(0.1, 0.085, 0.12) * s, torso_base * translation(0.01 * s, 0, torso_h + 0.15 * s),
                skin);
  for (int side = 0; side < 2; ++side) {
    const double sy = side ? -1 : 1;
    const Transform sh = torso_base * translation(0, sy * 0.23 * s, torso_h - 0.05 * s);
    double up = 0.35 * std::sin(phase + (1 - side) * kPi), fore = -0.25 + 0.15 * std::sin(phase + (1 - side) * kPi);
    if (o.posture == Posture::kCarrying) {
      up = -0.45;
      fore = -1.0;
    }
    if (o.posture == Posture::kSitting) {
      up = -0.3;
      fore = -0.9;
    }
    if (o.posture == Posture::kBending) {
      up = -0.6 - torso_pitch * 0.5;
      fore = -0.3;
    }
    const double ua = 0.3 * s, fa = 0.27 * s;
    add_box(*m, Eigen::Vector3d(0.1 * s, 0.1 * s, ua), limb(sh, up, ua), cloth);
    const Transform el = sh * rot_y(up) * translation(0, 0, -ua);
    add_box(*m, Eigen::Vector3d(0.08 * s, 0.08 * s, fa), limb(el, fore, fa), skin);
  }
  if (o.posture == Posture::kCarrying) {
    // The carried box sits in front of the chest, between the hands.
    Attr box{extra_class, Material::kCardboard, 0, true};
    const Eigen::Vector3d e = o.extra_size;
    add_box(*m, e, hip * translation(0.2 * s + e.x() / 2, 0, 0.25 * s), box);
  }
}

void wheel(Mesh* m, double r, double w, const Eigen::Vector3d& c, const Attr& a) {
  add_cylinder(*m, r, w, translation(c.x(), c.y() - w / 2, c.z()) * rot_x(-kPi / 2), a, 10);
}

void robot_mesh(const SceneObject& o, Mesh* m) {
  const double s = o.scale;
  Attr body{o.class_id, Material::kPlastic, 0, true}, dark{o.class_id, Material::kRubber, 0, true},
      screen{o.class_id, Material::kScreen, 0, true}, metal{o.class_id, Material::kMetal, 0, true};
  if (s > 1.2) {  // an AGV: low platform with a mast
    add_box(*m, Eigen::Vector3d(1.1, 0.7, 0.3), translation(0, 0, 0.2), body);
    add_box(*m, Eigen::Vector3d(0.15, 0.15, 1.2), translation(-0.4, 0, 0.95), metal);
    add_box(*m, Eigen::Vector3d(0.05, 0.3, 0.2), translation(0.56, 0, 0.25), screen);
    return;
  }
  add_cylinder(*m, 0.28 * s, 0.25 * s, translation(0, 0, 0.02), dark, 14);
  add_box(*m, Eigen::Vector3d(0.34, 0.42, 0.6) * s, translation(0, 0, (0.27 + 0.3) * s), body);
  add_box(*m, Eigen::Vector3d(0.22, 0.3, 0.22) * s, translation(0.02 * s, 0, 1.0 * s), body);
  add_box(*m, Eigen::Vector3d(0.02, 0.24, 0.14) * s, translation(0.135 * s, 0, 1.0 * s), screen);
}

void cart_mesh(const SceneObject& o, Mesh* m) {
  Attr a{o.class_id, Material::kMetal, 0, true}, r{o.class_id, Material::kRubber, 0, true},
      load{o.class_id, Material::kCardboard, 0, true};
  add_box(*m, Eigen::Vector3d(1.2, 0.7, 0.05), translation(0, 0, 0.3), a);
  for (int i = 0; i < 4; ++i)
    wheel(m, 0.1, 0.05, Eigen::Vector3d((i & 1) ? 0.45 : -0.45, (i & 2) ? 0.3 : -0.3, 0.1), r);
  add_box(*m, Eigen::Vector3d(0.04, 0.6, 0.7), translation(-0.58, 0, 0.65), a);
  if (o.extra_size.z() > 0) add_box(*m, o.extra_size, translation(0, 0, 0.325 + o.extra_size.z() / 2), load);
}

void vehicle_mesh(const SceneObject& o, Mesh* m) {
  Attr paint{o.class_id, Material::kPaint, 0, true}, tyre{o.class_id, Material::kRubber, 0, true},
      glass{o.class_id, Material::kScreen, 0, true};
  const double s = o.scale;
  add_box(*m, Eigen::Vector3d(4.3 * s, 1.8, 0.75), translation(0, 0, 0.68), paint);
  add_box(*m, Eigen::Vector3d(2.3 * s, 1.6, 0.55), translation(-0.2 * s, 0, 1.32), glass);
  add_box(*m, Eigen::Vector3d(2.2 * s, 1.62, 0.06), translation(-0.2 * s, 0, 1.6), paint);
  for (int i = 0; i < 4; ++i)
    wheel(m, 0.33, 0.22, Eigen::Vector3d((i & 1) ? 1.35 * s : -1.35 * s, (i & 2) ? 0.8 : -0.8, 0.33), tyre);
}

void bicycle_mesh(const SceneObject& o, double walked_m, Mesh* m) {
  Attr frame{o.class_id, Material::kMetal, 0, true}, tyre{o.class_id, Material::kRubber, 0, true},
      rider{o.class_id, Material::kFabric, 0, true}, skin{o.class_id, Material::kSkin, 0, true};
  wheel(m, 0.34, 0.04, Eigen::Vector3d(0.52, 0, 0.34), tyre);
  wheel(m, 0.34, 0.04, Eigen::Vector3d(-0.52, 0, 0.34), tyre);
  add_box(*m, Eigen::Vector3d(0.95, 0.04, 0.04), translation(0, 0, 0.62) * rot_y(0.15), frame);
  add_box(*m, Eigen::Vector3d(0.04, 0.04, 0.5), translation(-0.15, 0, 0.55) * rot_y(-0.3), frame);
  add_box(*m, Eigen::Vector3d(0.04, 0.04, 0.55), translation(0.45, 0, 0.65) * rot_y(0.35), frame);
  add_box(*m, Eigen::Vector3d(0.05, 0.55, 0.04), translation(0.38, 0, 0.95), frame);
  if (o.motion.speed_mps > 0) {  // a rider pedalling (cyclist = bicycle class, as annotated)
    const double ph = walked_m / 0.35;
    add_box(*m, Eigen::Vector3d(0.22, 0.34, 0.6), translation(-0.05, 0, 1.25) * rot_y(0.45), rider);
    add_ellipsoid(*m, Eigen::Vector3d(0.1, 0.085, 0.12), translation(0.12, 0, 1.65), skin);
    for (int side = 0; side < 2; ++side) {
      const double a = 0.5 * std::sin(ph + side * kPi);
      add_box(*m, Eigen::Vector3d(0.12, 0.12, 0.75), limb(translation(-0.2, side ? -0.1 : 0.1, 0.98), -0.6 + a, 0.75),
              rider);
      add_box(*m, Eigen::Vector3d(0.5, 0.07, 0.07), translation(0.15, side ? -0.2 : 0.2, 1.25) * rot_y(0.6), rider);
    }
  }
}

}  // namespace

int32_t Scene::add_object(uint8_t class_id, const std::string& kind, bool dynamic, uint32_t appearance_seed) {
  SceneObject o;
  o.instance_id = static_cast<int32_t>(objects.size()) + 1;
  o.class_id = class_id;
  o.kind = kind;
  o.dynamic = dynamic;
  o.appearance_seed = appearance_seed;
  objects.push_back(o);
  return static_cast<int32_t>(objects.size()) - 1;
}

Mesh Scene::object_local_mesh(int32_t idx, double t, Transform* T_scene_from_local) const {
  const SceneObject& o = objects.at(idx);
  Mesh m;
  Eigen::Vector2d xy;
  double yaw;
  o.motion.pose_at(t, &xy, &yaw);
  const double walked = o.motion.speed_mps * t + o.motion.start_s;
  switch (o.dyn_kind) {
    case DynamicKind::kPedestrian: {
      // A carried box is labelled as the class set's small-object class (it shares the box).
      uint8_t extra = o.class_id;
      if (o.posture == Posture::kCarrying) {
        bool found = false;
        for (const char* n : {"objects", "static_objects", "obstacle"})
          for (const auto& c : classes.classes)
            if (!found && c.name == n) {
              extra = c.id;
              found = true;
            }
      }
      pedestrian_mesh(o, t, walked, &m, extra);
      break;
    }
    case DynamicKind::kRobot: robot_mesh(o, &m); break;
    case DynamicKind::kCart: cart_mesh(o, &m); break;
    case DynamicKind::kVehicle: vehicle_mesh(o, &m); break;
    case DynamicKind::kBicycle: bicycle_mesh(o, walked, &m); break;
  }
  std::fill(m.object.begin(), m.object.end(), idx);
  if (T_scene_from_local) *T_scene_from_local = translation(xy.x(), xy.y(), 0) * rot_z(yaw);
  return m;
}

Mesh Scene::dynamic_mesh(double t) const {
  Mesh out;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!objects[i].dynamic) continue;
    Transform T;
    const Mesh m = object_local_mesh(static_cast<int32_t>(i), t, &T);
    out.append(m, T);
  }
  return out;
}

std::vector<Box> Scene::boxes(double t, const Transform& T_frame_from_scene, double margin_m) const {
  std::vector<Box> out;
  const Eigen::Vector3d xf = T_frame_from_scene.linear() * Eigen::Vector3d::UnitX();
  const double yaw_frame = std::atan2(xf.y(), xf.x());
  for (size_t i = 0; i < objects.size(); ++i) {
    const SceneObject& o = objects[i];
    if (!o.dynamic) continue;
    Transform T;
    const Mesh m = object_local_mesh(static_cast<int32_t>(i), t, &T);
    Eigen::AlignedBox3d bb;
    for (const auto& v : m.vertices) bb.extend(v.cast<double>());
    const Transform T_local_from_scene = T.inverse();
    for (const auto& p : o.support_points_scene) bb.extend(T_local_from_scene * p);
    Box b;
    b.id = o.instance_id;
    b.class_id = o.class_id;
    b.center_m = T_frame_from_scene * (T * bb.center());
    b.size_m = bb.sizes() + Eigen::Vector3d::Constant(2 * margin_m);
    b.yaw_rad = std::remainder(yaw_of(T) + yaw_frame, 2 * kPi);
    b.special_posture = o.dyn_kind == DynamicKind::kPedestrian && o.posture != Posture::kWalking;
    out.push_back(b);
  }
  return out;
}

// ---------------------------------------------------------------- sampling

void sample_surfaces(const Mesh& mesh, const std::vector<SceneObject>& objects, double spacing, const Transform& T,
                     SurfaceSamples* out, const std::optional<Eigen::AlignedBox3d>& crop) {
  if (!(spacing > 0)) throw std::invalid_argument("sample_surfaces: spacing must be positive");
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d tt = T.translation();
  for (size_t k = 0; k < mesh.triangles.size(); ++k) {
    const auto& tri = mesh.triangles[k];
    const Eigen::Vector3d a = R * mesh.vertices[tri[0]].cast<double>() + tt;
    const Eigen::Vector3d b = R * mesh.vertices[tri[1]].cast<double>() + tt;
    const Eigen::Vector3d c = R * mesh.vertices[tri[2]].cast<double>() + tt;
    if (crop) {
      Eigen::AlignedBox3d tb(a);
      tb.extend(b);
      tb.extend(c);
      if (!crop->intersects(tb)) continue;
    }
    const double e = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(e / spacing)));
    const int32_t obj = mesh.object[k];
    const int32_t inst =
        (obj >= 0 && size_t(obj) < objects.size() && objects[obj].dynamic) ? objects[obj].instance_id : 0;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n);
        if (crop && !crop->contains(p)) continue;
        out->xyz_m.push_back(p.cast<float>());
        out->label.push_back(mesh.class_id[k]);
        out->instance.push_back(inst);
      }
  }
}

}  // namespace hocc::sim
