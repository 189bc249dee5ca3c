// Furniture, walls and dynamic objects of the procedural scene generators (data/sim/gen_parts.h).
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "data/sim/gen_parts.h"

namespace hocc::sim::gen {

/// Footprint of a local box (depth along x, width along y) at pose (x, y, yaw multiple of 90 deg).
Footprint footprint(double x, double y, double yaw, double depth, double width) {
  const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  const double hx = 0.5 * (depth * c + width * s), hy = 0.5 * (depth * s + width * c);
  return {V2(x - hx, y - hy), V2(x + hx, y + hy)};
}

// ---------------------------------------------------------------- furniture (local frames:
// origin on the floor at the footprint centre, +x = front, facing away from the wall)

void chair(Gen& g, const Transform& T, int32_t o) {
  Mesh m;
  const Attr a = g.at(o, g.P(0.5) ? Material::kWood : Material::kPlastic);
  add_box(m, V3(0.45, 0.45, 0.05), translation(0, 0, 0.45), a);
  for (int i = 0; i < 4; ++i)
    add_box(m, V3(0.04, 0.04, 0.43), translation((i & 1) ? 0.19 : -0.19, (i & 2) ? 0.19 : -0.19, 0.215), a);
  add_box(m, V3(0.04, 0.43, 0.45), translation(-0.205, 0, 0.7), a);
  g.sc.static_mesh.append(m, T);
}

void table(Gen& g, const Transform& T, int32_t o, double L, double W, double H) {
  Mesh m;
  const Attr a = g.at(o, Material::kWood);
  add_box(m, V3(L, W, 0.04), translation(0, 0, H - 0.02), a);
  for (int i = 0; i < 4; ++i)
    add_box(m, V3(0.05, 0.05, H - 0.04),
            translation((i & 1) ? L / 2 - 0.06 : -L / 2 + 0.06, (i & 2) ? W / 2 - 0.06 : -W / 2 + 0.06, (H - 0.04) / 2),
            a);
  g.sc.static_mesh.append(m, T);
}

void small_object(Gen& g, const Transform& T) {
  const int32_t o = g.obj(g.pick({"objects", "static_objects", "obstacle"}), "small object");
  Mesh m;
  switch (g.I(0, 3)) {
    case 0:
      add_cylinder(m, g.U(0.03, 0.05), g.U(0.08, 0.12), Transform::Identity(), g.at(o, Material::kCeramic), 10);
      break;
    case 1:
      add_cylinder(m, g.U(0.03, 0.045), g.U(0.2, 0.3), Transform::Identity(), g.at(o, Material::kPlastic), 8);
      break;
    case 2: {
      const V3 s(g.U(0.15, 0.3), g.U(0.1, 0.25), g.U(0.03, 0.08));
      add_box(m, s, translation(0, 0, s.z() / 2), g.at(o, Material::kCardboard));
      break;
    }
    default: {
      const V3 s(g.U(0.2, 0.45), g.U(0.2, 0.4), g.U(0.15, 0.4));
      add_box(m, s, translation(0, 0, s.z() / 2), g.at(o, Material::kCardboard));
      break;
    }
  }
  g.sc.static_mesh.append(m, T);
}

void plant(Gen& g, const Transform& T) {
  const int32_t o = g.obj("plant", "plant");
  Mesh m;
  add_cylinder(m, 0.16, 0.3, Transform::Identity(), g.at(o, Material::kCeramic), 10);
  const double h = g.U(0.5, 1.2);
  add_cylinder(m, 0.02, h * 0.6, translation(0, 0, 0.3), g.at(o, Material::kBark), 6);
  for (int i = 0; i < 3; ++i)
    add_ellipsoid(m, V3(g.U(0.18, 0.3), g.U(0.18, 0.3), g.U(0.15, 0.3)),
                  translation(g.U(-0.08, 0.08), g.U(-0.08, 0.08), 0.3 + h * g.U(0.5, 0.9)),
                  g.at(o, Material::kFoliage));
  g.sc.static_mesh.append(m, T);
}

void lamp(Gen& g, const Transform& T) {
  const int32_t o = g.obj("other", "floor lamp");
  Mesh m;
  add_cylinder(m, 0.15, 0.03, Transform::Identity(), g.at(o, Material::kMetal), 10);
  add_cylinder(m, 0.015, 1.5, Transform::Identity(), g.at(o, Material::kMetal), 6);
  add_cylinder(m, 0.2, 0.25, translation(0, 0, 1.45), g.at(o, Material::kFabric), 10);
  g.sc.static_mesh.append(m, T);
}

void build_item(Gen& g, const Item& it, const Transform& T) {
  Mesh m;
  const double d = it.depth, w = it.width;
  if (it.kind == "sofa") {
    const int32_t o = g.obj("furniture", "sofa");
    const Attr a = g.at(o, Material::kFabric);
    add_box(m, V3(d, w, 0.42), translation(0, 0, 0.21), a);
    add_box(m, V3(0.2, w, 0.45), translation(-d / 2 + 0.1, 0, 0.645), a);
    add_box(m, V3(d, 0.18, 0.25), translation(0, w / 2 - 0.09, 0.545), a);
    add_box(m, V3(d, 0.18, 0.25), translation(0, -w / 2 + 0.09, 0.545), a);
  } else if (it.kind == "cabinet" || it.kind == "wardrobe" || it.kind == "bookshelf" || it.kind == "counter") {
    const int32_t o = g.obj("furniture", it.kind);
    const double h = it.kind == "wardrobe"    ? 2.0
                     : it.kind == "bookshelf" ? 1.8
                     : it.kind == "counter"   ? 0.9
                                              : g.U(0.5, 0.9);
    add_box(m, V3(d, w, h), translation(0, 0, h / 2), g.at(o, Material::kWood));
    if (it.kind == "bookshelf")
      for (int i = 0; i < 4; ++i) {
        const int32_t b = g.obj("objects", "books");
        add_box(m, V3(d * 0.25, w * 0.8, 0.25), translation(d / 2 + d * 0.12, 0, 0.2 + 0.42 * i),
                g.at(b, Material::kCardboard));
      }
    if (it.kind == "cabinet" && g.P(0.7)) {  // a TV on the low cabinet
      const int32_t tv = g.obj("appliance", "tv");
      add_box(m, V3(0.06, std::min(w * 0.8, 1.2), 0.65), translation(-d / 4, 0, h + 0.35), g.at(tv, Material::kScreen));
    }
    if (it.kind == "counter") {
      const int32_t st = g.obj("appliance", "stove");
      add_box(m, V3(d * 0.8, 0.6, 0.04), translation(0, -w / 4, 0.92), g.at(st, Material::kMetal));
      const int32_t mw = g.obj("appliance", "microwave");
      add_box(m, V3(0.38, 0.5, 0.3), translation(-0.05, w / 4, 1.05), g.at(mw, Material::kMetal));
    }
  } else if (it.kind == "fridge" || it.kind == "washer") {
    const int32_t o = g.obj("appliance", it.kind);
    const double h = it.kind == "fridge" ? 1.8 : 0.85;
    add_box(m, V3(d, w, h), translation(0, 0, h / 2), g.at(o, Material::kMetal));
  } else if (it.kind == "bed") {
    const int32_t o = g.obj("furniture", "bed");
    add_box(m, V3(d, w, 0.3), translation(0, 0, 0.15), g.at(o, Material::kWood));
    add_box(m, V3(d - 0.1, w - 0.1, 0.22), translation(0, 0, 0.41), g.at(o, Material::kFabric));
    add_box(m, V3(0.08, w, 0.9), translation(-d / 2 + 0.04, 0, 0.45), g.at(o, Material::kWood));
  } else if (it.kind == "desk") {
    const int32_t o = g.obj("table", "desk");
    table(g, T, o, d, w);
    const int32_t c = g.obj("chair", "chair");
    chair(g, T * translation(d / 2 + 0.1, 0, 0) * rot_z(kPi), c);
    if (g.P(0.6)) {
      const int32_t pc = g.obj("appliance", "monitor");
      add_box(m, V3(0.05, 0.55, 0.35), translation(-d / 4, 0, 0.95), g.at(pc, Material::kScreen));
    }
    small_object(g, T * translation(g.U(-0.1, 0.1), g.U(-w / 3, w / 3), 0.75));
  } else if (it.kind == "plant") {
    plant(g, T);
  } else if (it.kind == "lamp") {
    lamp(g, T);
  }
  if (!m.triangles.empty()) g.sc.static_mesh.append(m, T);
}

// ---------------------------------------------------------------- walls

/// A straight wall from `a` along +x (axis 0) or +y (axis 1), with openings; builds the wall
/// pieces (class wall) and the fills (door, window).
void wall(Gen& g, V2 a, int axis, double len, double thick, double H, std::vector<Opening> ops, Material mat) {
  std::sort(ops.begin(), ops.end(), [](const Opening& x, const Opening& y) { return x.s0 < y.s0; });
  const int32_t w = g.obj("wall", "wall");
  const Attr wa = g.at(w, mat);
  auto piece = [&](double s0, double s1, double z0, double z1, const Attr& at, double th) {
    if (s1 - s0 < 1e-4 || z1 - z0 < 1e-4) return;
    V3 lo, hi;
    if (axis == 0) {
      lo = V3(a.x() + s0, a.y() - th / 2, z0);
      hi = V3(a.x() + s1, a.y() + th / 2, z1);
    } else {
      lo = V3(a.x() - th / 2, a.y() + s0, z0);
      hi = V3(a.x() + th / 2, a.y() + s1, z1);
    }
    add_aabb(g.sc.static_mesh, lo, hi, at);
  };
  double s = 0;
  for (const auto& o : ops) {
    piece(s, o.s0, 0, H, wa, thick);
    piece(o.s0, o.s1, 0, o.z0, wa, thick);
    piece(o.s0, o.s1, o.z1, H, wa, thick);
    if (o.type == 2) {
      const int32_t win = g.obj("window", "window");
      piece(o.s0, o.s1, o.z0 + 0.04, o.z1 - 0.04, Attr{g.sc.objects[win].class_id, Material::kGlass, win, false},
            0.012);
      const Attr fr = g.at(win, Material::kPaint);
      piece(o.s0, o.s1, o.z0, o.z0 + 0.04, fr, thick * 0.6);
      piece(o.s0, o.s1, o.z1 - 0.04, o.z1, fr, thick * 0.6);
      piece(o.s0, o.s0 + 0.04, o.z0, o.z1, fr, thick * 0.6);
      piece(o.s1 - 0.04, o.s1, o.z0, o.z1, fr, thick * 0.6);
      piece(0.5 * (o.s0 + o.s1) - 0.02, 0.5 * (o.s0 + o.s1) + 0.02, o.z0, o.z1, fr, thick * 0.6);
    } else {
      const int32_t d = g.obj("door", o.type == 1 ? "closed door" : "open door");
      const Attr da = g.at(d, Material::kWood);
      if (o.type == 1) {
        piece(o.s0, o.s1, 0, o.z1, da, 0.05);
      } else {
        // Leaf swung open by 90 degrees about the hinge at s0, lying against the normal side.
        const double wdt = o.s1 - o.s0 - 0.02;
        V3 lo, hi;
        const double n0 = o.side > 0 ? thick / 2 : -thick / 2 - wdt, n1 = n0 + wdt;
        if (axis == 0) {
          lo = V3(a.x() + o.s0, a.y() + n0, 0.01);
          hi = V3(a.x() + o.s0 + 0.04, a.y() + n1, o.z1 - 0.01);
        } else {
          lo = V3(a.x() + n0, a.y() + o.s0, 0.01);
          hi = V3(a.x() + n1, a.y() + o.s0 + 0.04, o.z1 - 0.01);
        }
        add_aabb(g.sc.static_mesh, lo, hi, da);
        g.taken.push_back({lo.head<2>(), hi.head<2>()});
      }
    }
    s = o.s1;
  }
  piece(s, len, 0, H, wa, thick);
  // Walls are obstacles for furniture placement too.
  if (axis == 0) g.taken.push_back({V2(a.x(), a.y() - thick / 2), V2(a.x() + len, a.y() + thick / 2)});
  else g.taken.push_back({V2(a.x() - thick / 2, a.y()), V2(a.x() + thick / 2, a.y() + len)});
}

/// Windows spread along an exterior wall of length `len` (avoiding [skip0, skip1]).
std::vector<Opening> windows(Gen& g, double len, int count) {
  std::vector<Opening> o;
  for (int i = 0; i < count; ++i) {
    const double w = g.U(1.0, 1.8);
    const double c = len * (i + 0.5) / count;
    if (c - w / 2 < 0.4 || c + w / 2 > len - 0.4) continue;
    o.push_back({c - w / 2, c + w / 2, g.U(0.8, 1.0), g.U(2.0, 2.2), 2, 1});
  }
  return o;
}

// ---------------------------------------------------------------- dynamic objects

void add_walkers(Gen& g, const SceneParams& p, const FreeMap& fm_person, const FreeMap& fm_robot,
                 const std::string& robot_class, double robot_scale) {
  const std::vector<uint8_t> region = fm_person.reachable(*fm_person.largest_region_point());
  auto path_for = [&](const FreeMap& fm, const std::vector<uint8_t>* mask) -> std::vector<V2> {
    for (int tries = 0; tries < 30; ++tries) {
      const auto a = fm.random_free(g.rng, mask), b = fm.random_free(g.rng, mask);
      if (!a || !b || (*a - *b).norm() < 3) continue;
      if (auto pl = fm.plan(*a, *b)) return *pl;
    }
    const auto a = fm.random_free(g.rng, mask);
    return a ? std::vector<V2>{*a} : std::vector<V2>{};
  };
  for (int i = 0; i < p.pedestrians; ++i) {
    auto pts = path_for(fm_person, &region);
    if (pts.empty()) continue;
    const int32_t o = g.obj("pedestrian", "pedestrian", true);
    SceneObject& ob = g.sc.objects[o];
    ob.dyn_kind = DynamicKind::kPedestrian;
    ob.scale = g.U(0.92, 1.08);
    ob.posture = Posture::kWalking;
    ob.motion.points = pts;
    ob.motion.speed_mps = g.U(0.8, 1.4);
    ob.motion.start_s = g.U(0, 2 * ob.motion.length());
    ob.motion.fixed_yaw_rad = g.U(-kPi, kPi);
  }
  // Robots avoid the same static obstacles with their own clearance.
  const auto rreg = fm_robot.largest_region_point();
  const std::vector<uint8_t> rregion = rreg ? fm_robot.reachable(*rreg) : std::vector<uint8_t>{};
  for (int i = 0; i < p.robots && rreg; ++i) {
    auto pts = path_for(fm_robot, &rregion);
    if (pts.empty()) continue;
    const int32_t o = g.obj(robot_class, "robot", true);
    SceneObject& ob = g.sc.objects[o];
    ob.dyn_kind = DynamicKind::kRobot;
    ob.scale = robot_scale * g.U(0.9, 1.1);
    ob.motion.points = pts;
    ob.motion.speed_mps = g.U(0.4, 1.0);
    ob.motion.start_s = g.U(0, 2 * ob.motion.length());
  }
}

/// Special postures: sitting on a (new) chair, bending over a box on the floor, carrying a box.
void add_special(Gen& g, const SceneParams& p, const FreeMap& fm) {
  const std::vector<uint8_t> region = fm.reachable(*fm.largest_region_point());
  for (int i = 0; i < p.special_postures; ++i) {
    const int kind = i % 3;
    const auto at = fm.random_free(g.rng, &region);
    if (!at) return;
    const int32_t o = g.obj("pedestrian",
                            kind == 0   ? "sitting pedestrian"
                            : kind == 1 ? "bending pedestrian"
                                        : "carrying pedestrian",
                            true);
    SceneObject& ob = g.sc.objects[o];
    ob.dyn_kind = DynamicKind::kPedestrian;
    ob.scale = g.U(0.95, 1.05);
    ob.motion.fixed_yaw_rad = std::round(g.U(-2, 2)) * kPi / 2;
    ob.motion.points = {*at};
    const Transform T = pose2(at->x(), at->y(), ob.motion.fixed_yaw_rad);
    if (kind == 0 || kind == 1) {
      ob.posture = kind == 0 ? Posture::kSitting : Posture::kBending;
      // The other object inside the box: the chair sat on, or the box bent over.
      const size_t before = g.sc.static_mesh.vertices.size();
      if (kind == 0) {
        const int32_t c = g.obj(g.pick({"chair", "static_objects", "others"}), "chair (occupied)");
        chair(g, T, c);
        g.sc.objects[o].support_object = c;
      } else {
        const size_t nobj = g.sc.objects.size();
        small_object(g, T * translation(0.45, 0, 0));
        g.sc.objects[o].support_object = static_cast<int32_t>(nobj);
      }
      Eigen::AlignedBox3d bb;
      for (size_t v = before; v < g.sc.static_mesh.vertices.size(); ++v)
        bb.extend(g.sc.static_mesh.vertices[v].cast<double>());
      for (int c = 0; c < 8; ++c)
        g.sc.objects[o].support_points_scene.push_back(bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
    } else {
      ob.posture = Posture::kCarrying;
      ob.extra_size = V3(g.U(0.25, 0.4), g.U(0.3, 0.45), g.U(0.2, 0.35));
      // A carrier walks: give it a path from its spot.
      for (int tries = 0; tries < 20; ++tries) {
        const auto b = fm.random_free(g.rng, &region);
        if (!b || (*b - *at).norm() < 3) continue;
        if (auto pl = fm.plan(*at, *b)) {
          g.sc.objects[o].motion.points = *pl;
          g.sc.objects[o].motion.speed_mps = g.U(0.7, 1.1);
          break;
        }
      }
    }
  }
}

}  // namespace hocc::sim::gen
