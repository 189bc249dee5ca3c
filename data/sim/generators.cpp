// Procedural scene generators: home (apartment), industrial (hall), outdoor (street).
//
// Each generator lays out static geometry first, then builds the free-space map of the walker
// and uses it to give dynamic objects collision-free paths. All randomness comes from one
// std::mt19937_64 seeded with the scene seed, consumed in a fixed order.
#include <algorithm>
#include <cmath>

#include "core/config.h"
#include "core/error.h"
#include "data/sim/scene.h"
#include "data/sim/walk.h"

namespace hocc::sim {

namespace {
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
Transform pose2(double x, double y, double yaw) { return translation(x, y, 0) * rot_z(yaw); }

struct Gen {
  Scene& sc;
  std::mt19937_64 rng;
  std::vector<Footprint> taken;  // placed footprints (scene xy), for non-overlap
  Gen(Scene& s, uint64_t seed) : sc(s), rng(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int I(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
  bool P(double p) { return U(0, 1) < p; }
  uint32_t seed32() { return static_cast<uint32_t>(rng() >> 32); }
  int32_t obj(const std::string& cls, const std::string& kind, bool dyn = false) {
    return sc.add_object(sc.cls(cls), kind, dyn, seed32());
  }
  Attr at(int32_t o, Material m, bool shadow = true) {
    return Attr{sc.objects[o].class_id, m, o, shadow};
  }
  Attr at_cls(int32_t o, const std::string& cls, Material m) { return Attr{sc.cls(cls), m, o, true}; }
  /// First class of `names` that the class set has (so that generators work across class sets).
  std::string pick(std::initializer_list<const char*> names) const {
    for (const char* n : names)
      for (const auto& c : sc.classes.classes)
        if (c.name == n) return n;
    throw InputError("class set '" + sc.classes.name + "' has none of the classes the generator needs here");
  }
  bool overlaps(const Footprint& f, double gap) const {
    for (const auto& t : taken)
      if (f.lo.x() < t.hi.x() + gap && t.lo.x() < f.hi.x() + gap && f.lo.y() < t.hi.y() + gap && t.lo.y() < f.hi.y() + gap)
        return true;
    return false;
  }
};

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
  for (int i = 0; i < 4; ++i) add_box(m, V3(0.04, 0.04, 0.43), translation((i & 1) ? 0.19 : -0.19, (i & 2) ? 0.19 : -0.19, 0.215), a);
  add_box(m, V3(0.04, 0.43, 0.45), translation(-0.205, 0, 0.7), a);
  g.sc.static_mesh.append(m, T);
}

void table(Gen& g, const Transform& T, int32_t o, double L, double W, double H = 0.75) {
  Mesh m;
  const Attr a = g.at(o, Material::kWood);
  add_box(m, V3(L, W, 0.04), translation(0, 0, H - 0.02), a);
  for (int i = 0; i < 4; ++i)
    add_box(m, V3(0.05, 0.05, H - 0.04), translation((i & 1) ? L / 2 - 0.06 : -L / 2 + 0.06, (i & 2) ? W / 2 - 0.06 : -W / 2 + 0.06, (H - 0.04) / 2), a);
  g.sc.static_mesh.append(m, T);
}

void small_object(Gen& g, const Transform& T) {
  const int32_t o = g.obj(g.pick({"objects", "static_objects", "obstacle"}), "small object");
  Mesh m;
  switch (g.I(0, 3)) {
    case 0: add_cylinder(m, g.U(0.03, 0.05), g.U(0.08, 0.12), Transform::Identity(), g.at(o, Material::kCeramic), 10); break;
    case 1: add_cylinder(m, g.U(0.03, 0.045), g.U(0.2, 0.3), Transform::Identity(), g.at(o, Material::kPlastic), 8); break;
    case 2: { const V3 s(g.U(0.15, 0.3), g.U(0.1, 0.25), g.U(0.03, 0.08)); add_box(m, s, translation(0, 0, s.z() / 2), g.at(o, Material::kCardboard)); break; }
    default: { const V3 s(g.U(0.2, 0.45), g.U(0.2, 0.4), g.U(0.15, 0.4)); add_box(m, s, translation(0, 0, s.z() / 2), g.at(o, Material::kCardboard)); break; }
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
    add_ellipsoid(m, V3(g.U(0.18, 0.3), g.U(0.18, 0.3), g.U(0.15, 0.3)), translation(g.U(-0.08, 0.08), g.U(-0.08, 0.08), 0.3 + h * g.U(0.5, 0.9)),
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

struct Item {
  std::string kind;
  double depth, width;
};

/// Builds a wall-standing item in its local frame; returns false for unknown kinds.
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
    const double h = it.kind == "wardrobe" ? 2.0 : it.kind == "bookshelf" ? 1.8 : it.kind == "counter" ? 0.9 : g.U(0.5, 0.9);
    add_box(m, V3(d, w, h), translation(0, 0, h / 2), g.at(o, Material::kWood));
    if (it.kind == "bookshelf")
      for (int i = 0; i < 4; ++i) {
        const int32_t b = g.obj("objects", "books");
        add_box(m, V3(d * 0.25, w * 0.8, 0.25), translation(d / 2 + d * 0.12, 0, 0.2 + 0.42 * i), g.at(b, Material::kCardboard));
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

struct Opening {
  double s0, s1;      // along the wall, metres from its start
  double z0, z1;
  int type;           // 0 = open doorway with a door leaf swung open, 1 = closed door, 2 = window
  int side;           // +1 / -1: which side an open door leaf swings to (normal direction)
};

/// A straight wall from `a` along +x (axis 0) or +y (axis 1), with openings; builds the wall
/// pieces (class wall) and the fills (door, window).
void wall(Gen& g, V2 a, int axis, double len, double thick, double H, std::vector<Opening> ops, Material mat) {
  std::sort(ops.begin(), ops.end(), [](const Opening& x, const Opening& y) { return x.s0 < y.s0; });
  const int32_t w = g.obj("wall", "wall");
  const Attr wa = g.at(w, mat);
  auto piece = [&](double s0, double s1, double z0, double z1, const Attr& at, double th) {
    if (s1 - s0 < 1e-4 || z1 - z0 < 1e-4) return;
    V3 lo, hi;
    if (axis == 0) { lo = V3(a.x() + s0, a.y() - th / 2, z0); hi = V3(a.x() + s1, a.y() + th / 2, z1); }
    else { lo = V3(a.x() - th / 2, a.y() + s0, z0); hi = V3(a.x() + th / 2, a.y() + s1, z1); }
    add_aabb(g.sc.static_mesh, lo, hi, at);
  };
  double s = 0;
  for (const auto& o : ops) {
    piece(s, o.s0, 0, H, wa, thick);
    piece(o.s0, o.s1, 0, o.z0, wa, thick);
    piece(o.s0, o.s1, o.z1, H, wa, thick);
    if (o.type == 2) {
      const int32_t win = g.obj("window", "window");
      piece(o.s0, o.s1, o.z0 + 0.04, o.z1 - 0.04, Attr{g.sc.objects[win].class_id, Material::kGlass, win, false}, 0.012);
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
        if (axis == 0) { lo = V3(a.x() + o.s0, a.y() + n0, 0.01); hi = V3(a.x() + o.s0 + 0.04, a.y() + n1, o.z1 - 0.01); }
        else { lo = V3(a.x() + n0, a.y() + o.s0, 0.01); hi = V3(a.x() + n1, a.y() + o.s0 + 0.04, o.z1 - 0.01); }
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
    const int32_t o = g.obj("pedestrian", kind == 0 ? "sitting pedestrian" : kind == 1 ? "bending pedestrian" : "carrying pedestrian", true);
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
      for (size_t v = before; v < g.sc.static_mesh.vertices.size(); ++v) bb.extend(g.sc.static_mesh.vertices[v].cast<double>());
      for (int c = 0; c < 8; ++c) g.sc.objects[o].support_points_scene.push_back(bb.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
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

// ---------------------------------------------------------------- home

void gen_home(Gen& g, const SceneParams& p) {
  Scene& sc = g.sc;
  const double W = g.U(p.size_min_m.x(), p.size_max_m.x()), D = g.U(p.size_min_m.y(), p.size_max_m.y());
  const double H = 2.6, th = 0.15, cw = 1.5;
  const double yc = g.U(0.4 * D - cw / 2, 0.6 * D - cw / 2);  // corridor y range [yc, yc + cw]
  const double xs = g.U(0.35 * W, 0.65 * W), xn = g.U(0.35 * W, 0.65 * W);
  sc.bounds_lo = V2(-0.5, -0.5);
  sc.bounds_hi = V2(W + 0.5, D + 0.5);
  sc.light_dir = Eigen::Vector3f(0.25f, 0.15f, 0.95f).normalized();
  sc.light_strength = 0.6f;
  sc.ambient = 0.45f;
  sc.sky_rgb = Eigen::Vector3f(0.7f, 0.8f, 0.95f);

  struct Room { V2 lo, hi; std::string type; };
  std::vector<Room> rooms = {{V2(0, 0), V2(xs, yc), ""}, {V2(xs, 0), V2(W, yc), ""},
                             {V2(0, yc + cw), V2(xn, D), ""}, {V2(xn, yc + cw), V2(W, D), ""}};
  // The largest room is the living room; the others kitchen, bedroom, study in a seeded order.
  std::vector<size_t> order = {0, 1, 2, 3};
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return (rooms[a].hi - rooms[a].lo).prod() > (rooms[b].hi - rooms[b].lo).prod();
  });
  std::vector<std::string> types = {"kitchen", "bedroom", "study"};
  std::shuffle(types.begin(), types.end(), g.rng);
  rooms[order[0]].type = "living";
  for (int i = 0; i < 3; ++i) rooms[order[i + 1]].type = types[i];

  // Floors: one slab per room and the corridor (wood or tiles), ceiling over all (labelled wall,
  // casts no shadow so the key light reaches in like ceiling lights).
  auto floor = [&](V2 lo, V2 hi, Material m) {
    const int32_t f = g.obj("floor", "floor");
    add_aabb(sc.static_mesh, V3(lo.x(), lo.y(), -0.1), V3(hi.x(), hi.y(), 0), g.at(f, m));
  };
  for (const auto& r : rooms) floor(r.lo, r.hi, r.type == "kitchen" ? Material::kTiles : g.P(0.5) ? Material::kWood : Material::kTiles);
  floor(V2(0, yc), V2(W, yc + cw), Material::kTiles);
  {
    const int32_t c = g.obj("wall", "ceiling");
    add_aabb(sc.static_mesh, V3(-0.2, -0.2, H), V3(W + 0.2, D + 0.2, H + 0.1), Attr{sc.objects[c].class_id, Material::kPaint, c, false});
    // Outside: a garden ground and hedges seen through the windows ("other").
    const int32_t out = g.obj("other", "garden");
    const double m = 6;
    add_aabb(sc.static_mesh, V3(-m, -m, -0.15), V3(W + m, 0 - th, -0.05), g.at(out, Material::kGrass));
    add_aabb(sc.static_mesh, V3(-m, D + th, -0.15), V3(W + m, D + m, -0.05), g.at(out, Material::kGrass));
    add_aabb(sc.static_mesh, V3(-m, 0 - th, -0.15), V3(-th, D + th, -0.05), g.at(out, Material::kGrass));
    add_aabb(sc.static_mesh, V3(W + th, 0 - th, -0.15), V3(W + m, D + th, -0.05), g.at(out, Material::kGrass));
    for (int i = 0; i < 6; ++i) {
      const double ang = 2 * kPi * i / 6 + g.U(0, 0.5);
      const double r = std::max(W, D) * 0.5 + 3.5;
      add_ellipsoid(sc.static_mesh, V3(1.2, 1.2, 1.6), translation(W / 2 + r * std::cos(ang), D / 2 + r * std::sin(ang), 1.2),
                    g.at(out, Material::kFoliage));
    }
  }
  const Material paint = Material::kPaint;
  const double dw = 1.0;  // door width
  // Exterior walls with windows; the front door is at the corridor's west end.
  {
    auto wsouth = windows(g, W, 2 + (W > 12));
    wall(g, V2(0, 0), 0, W, th, H, wsouth, paint);
    auto wnorth = windows(g, W, 2 + (W > 12));
    wall(g, V2(0, D), 0, W, th, H, wnorth, paint);
    std::vector<Opening> west = {{yc + (cw - dw) / 2, yc + (cw + dw) / 2, 0, 2.05, 1, 1}};
    if (yc > 2.5) west.push_back({yc / 2 - 0.6, yc / 2 + 0.6, 0.9, 2.1, 2, 1});
    if (D - yc - cw > 2.5) west.push_back({(yc + cw + D) / 2 - 0.6, (yc + cw + D) / 2 + 0.6, 0.9, 2.1, 2, 1});
    wall(g, V2(0, 0), 1, D, th, H, west, paint);
    std::vector<Opening> east = {{yc + 0.2, yc + cw - 0.2, 0.9, 2.1, 2, 1}};
    wall(g, V2(W, 0), 1, D, th, H, east, paint);
  }
  // Corridor walls with a doorway (door leaf open into the room) to each room.
  std::vector<std::pair<V2, V2>> door_zones;  // keep-out squares in front of doorways
  auto doorway = [&](double x0, double x1, int side) {
    const double c = g.U(x0 + 0.9, std::max(x0 + 0.9, x1 - 0.9));
    return Opening{c - dw / 2, c + dw / 2, 0, 2.05, 0, side};
  };
  {
    Opening a = doorway(0, xs, -1), b = doorway(xs, W, -1);
    wall(g, V2(0, yc), 0, W, 0.1, H, {a, b}, paint);
    for (const auto& o : {a, b}) door_zones.push_back({V2(o.s0 - 0.1, yc - 1.2), V2(o.s1 + 1.0, yc + cw)});
    Opening c = doorway(0, xn, 1), d = doorway(xn, W, 1);
    wall(g, V2(0, yc + cw), 0, W, 0.1, H, {c, d}, paint);
    for (const auto& o : {c, d}) door_zones.push_back({V2(o.s0 - 0.1, yc), V2(o.s1 + 1.0, yc + cw + 1.2)});
    // Partitions between the rooms; one closed connecting door for variety.
    std::vector<Opening> ps;
    if (yc > 2.2 && g.P(0.6)) ps.push_back({yc / 2 - dw / 2, yc / 2 + dw / 2, 0, 2.05, 1, 1});
    wall(g, V2(xs, 0), 1, yc, 0.1, H, ps, paint);
    wall(g, V2(xn, yc + cw), 1, D - yc - cw, 0.1, H, {}, paint);
  }
  for (const auto& z : door_zones) g.taken.push_back({z.first, z.second});
  door_zones.clear();

  // Furniture along the walls of each room.
  auto place_wall_item = [&](const Room& r, const Item& it) -> bool {
    for (int tries = 0; tries < 40; ++tries) {
      const int side = g.I(0, 3);  // 0 south wall (faces +y), 1 north, 2 west (faces +x), 3 east
      const double inset = it.depth / 2 + 0.1;
      double x, y, yaw;
      const V2 lo = r.lo, hi = r.hi;
      if (side < 2) {
        x = g.U(lo.x() + it.width / 2 + 0.15, std::max(lo.x() + it.width / 2 + 0.15, hi.x() - it.width / 2 - 0.15));
        y = side == 0 ? lo.y() + inset : hi.y() - inset;
        yaw = side == 0 ? kPi / 2 : -kPi / 2;
      } else {
        y = g.U(lo.y() + it.width / 2 + 0.15, std::max(lo.y() + it.width / 2 + 0.15, hi.y() - it.width / 2 - 0.15));
        x = side == 2 ? lo.x() + inset : hi.x() - inset;
        yaw = side == 2 ? 0 : kPi;
      }
      Footprint f = footprint(x, y, yaw, it.depth + (it.kind == "desk" ? 0.7 : 0.0), it.width);
      if (it.kind == "desk") {  // the chair in front: shift the footprint outwards
        const V2 dir(std::cos(yaw), std::sin(yaw));
        f.lo += dir * 0.35;
        f.hi += dir * 0.35;
      }
      if (f.lo.x() < lo.x() || f.lo.y() < lo.y() || f.hi.x() > hi.x() || f.hi.y() > hi.y()) continue;
      if (g.overlaps(f, 0.05)) continue;
      g.taken.push_back(f);
      build_item(g, it, pose2(x, y, yaw));
      return true;
    }
    return false;
  };
  auto place_table_set = [&](const Room& r, int chairs) {
    const double L = g.U(1.0, 1.6), Wd = g.U(0.7, 0.9);
    for (int tries = 0; tries < 40; ++tries) {
      const double x = g.U(r.lo.x() + L / 2 + 0.9, std::max(r.lo.x() + L / 2 + 0.9, r.hi.x() - L / 2 - 0.9));
      const double y = g.U(r.lo.y() + Wd / 2 + 0.9, std::max(r.lo.y() + Wd / 2 + 0.9, r.hi.y() - Wd / 2 - 0.9));
      const Footprint f{V2(x - L / 2 - 0.5, y - Wd / 2 - 0.5), V2(x + L / 2 + 0.5, y + Wd / 2 + 0.5)};
      if (f.lo.x() < r.lo.x() || f.lo.y() < r.lo.y() || f.hi.x() > r.hi.x() || f.hi.y() > r.hi.y() || g.overlaps(f, 0.3)) continue;
      g.taken.push_back(f);
      const int32_t t = g.obj("table", "table");
      table(g, pose2(x, y, 0), t, L, Wd);
      for (int c = 0; c < chairs; ++c) {
        const int32_t ch = g.obj("chair", "chair");
        const double cx = x + (c % 2 ? 1 : -1) * L / 4, sgn = c < 2 ? 1 : -1;
        chair(g, pose2(cx, y + sgn * (Wd / 2 + 0.2), sgn > 0 ? -kPi / 2 : kPi / 2), ch);
      }
      const int n = static_cast<int>(std::round(g.U(1, 3) * p.clutter));
      for (int k = 0; k < n; ++k) small_object(g, translation(x + g.U(-L / 2 + 0.1, L / 2 - 0.1), y + g.U(-Wd / 2 + 0.1, Wd / 2 - 0.1), 0.75) * rot_z(g.U(0, kPi)));
      return;
    }
  };
  for (const auto& r : rooms) {
    std::vector<Item> items;
    if (r.type == "living") {
      items = {{"sofa", 0.9, g.U(1.6, 2.2)}, {"cabinet", 0.45, g.U(1.2, 1.8)}, {"plant", 0.5, 0.5}, {"lamp", 0.4, 0.4}, {"bookshelf", 0.35, 0.9}};
      place_table_set(r, 2);
    } else if (r.type == "kitchen") {
      items = {{"counter", 0.6, g.U(1.8, 2.6)}, {"fridge", 0.7, 0.7}, {"plant", 0.5, 0.5}};
      place_table_set(r, 4);
    } else if (r.type == "bedroom") {
      items = {{"bed", 2.0, g.U(1.4, 1.8)}, {"wardrobe", 0.6, g.U(1.2, 1.8)}, {"plant", 0.5, 0.5}, {"lamp", 0.4, 0.4}};
    } else {
      items = {{"desk", 0.7, 1.2}, {"bookshelf", 0.35, 1.0}, {"washer", 0.6, 0.6}, {"cabinet", 0.45, 1.0}};
    }
    for (const auto& it : items) place_wall_item(r, it);
    // Small objects on the floor (toys, boxes, bags).
    const int n = static_cast<int>(std::round(g.U(1, 3) * p.clutter));
    for (int k = 0; k < n; ++k)
      for (int tries = 0; tries < 20; ++tries) {
        const double x = g.U(r.lo.x() + 0.4, r.hi.x() - 0.4), y = g.U(r.lo.y() + 0.4, r.hi.y() - 0.4);
        const Footprint f{V2(x - 0.3, y - 0.3), V2(x + 0.3, y + 0.3)};
        if (g.overlaps(f, 0.1)) continue;
        g.taken.push_back(f);
        small_object(g, pose2(x, y, g.U(0, kPi)));
        break;
      }
  }
  sc.description = "home/apartment " + std::to_string(W).substr(0, 4) + " x " + std::to_string(D).substr(0, 4) +
                   " m: living, kitchen, bedroom, study, corridor";
  const FreeMap fm = FreeMap::build(sc);
  add_special(g, p, fm.inflated(0.35));
  add_walkers(g, p, fm.inflated(0.3), fm.inflated(0.4), "robot", 1.0);
}

// ---------------------------------------------------------------- industrial

void gen_industrial(Gen& g, const SceneParams& p) {
  Scene& sc = g.sc;
  const double W = g.U(p.size_min_m.x(), p.size_max_m.x()), D = g.U(p.size_min_m.y(), p.size_max_m.y());
  const double H = 6.0;
  sc.bounds_lo = V2(-0.5, -0.5);
  sc.bounds_hi = V2(W + 0.5, D + 0.5);
  sc.light_dir = Eigen::Vector3f(0.2f, 0.35f, 0.92f).normalized();
  sc.light_strength = 0.6f;
  sc.ambient = 0.45f;
  {
    const int32_t f = g.obj("floor", "floor");
    add_aabb(sc.static_mesh, V3(0, 0, -0.1), V3(W, D, 0), g.at(f, Material::kConcrete));
    const int32_t c = g.obj("wall", "roof");
    add_aabb(sc.static_mesh, V3(-0.2, -0.2, H), V3(W + 0.2, D + 0.2, H + 0.2), Attr{sc.objects[c].class_id, Material::kMetal, c, false});
  }
  wall(g, V2(0, 0), 0, W, 0.25, H, {}, Material::kConcrete);
  wall(g, V2(0, D), 0, W, 0.25, H, {}, Material::kConcrete);
  wall(g, V2(0, 0), 1, D, 0.25, H, {}, Material::kPaint);
  wall(g, V2(W, 0), 1, D, 0.25, H, {}, Material::kPaint);
  auto free_spot = [&](double dx, double dy, double gap, V2* c) {
    for (int t = 0; t < 60; ++t) {
      const V2 x(g.U(dx / 2 + 0.5, W - dx / 2 - 0.5), g.U(dy / 2 + 0.5, D - dy / 2 - 0.5));
      const Footprint f{x - V2(dx / 2, dy / 2), x + V2(dx / 2, dy / 2)};
      if (g.overlaps(f, gap)) continue;
      g.taken.push_back(f);
      *c = x;
      return true;
    }
    return false;
  };
  // Conveyors: long belts on legs with side rails.
  const int nconv = g.I(1, 3);
  for (int i = 0; i < nconv; ++i) {
    const double L = g.U(5, std::min(12.0, W * 0.5)), w = 0.8;
    V2 c;
    if (!free_spot(L, w, 1.5, &c)) continue;
    const int32_t o = g.obj("conveyor", "conveyor");
    Mesh m;
    add_box(m, V3(L, w, 0.12), translation(0, 0, 0.84), g.at(o, Material::kRubber));
    add_box(m, V3(L, 0.05, 0.12), translation(0, w / 2, 0.92), g.at(o, Material::kMetal));
    add_box(m, V3(L, 0.05, 0.12), translation(0, -w / 2, 0.92), g.at(o, Material::kMetal));
    for (double x = -L / 2 + 0.2; x < L / 2; x += 1.5)
      for (double y : {-w / 2 + 0.05, w / 2 - 0.05}) add_box(m, V3(0.06, 0.06, 0.78), translation(x, y, 0.39), g.at(o, Material::kMetal));
    sc.static_mesh.append(m, translation(c.x(), c.y(), 0));
    // Boxes riding on the belt are static objects.
    for (double x = -L / 2 + 0.5; x < L / 2 - 0.3; x += g.U(0.8, 2.0)) {
      const int32_t b = g.obj("static_objects", "box on conveyor");
      const V3 s(g.U(0.3, 0.5), g.U(0.3, 0.5), g.U(0.2, 0.4));
      add_box(sc.static_mesh, s, translation(c.x() + x, c.y(), 0.9 + s.z() / 2), g.at(b, Material::kCardboard));
    }
  }
  // Racks with boxes, pallets with stacks.
  const int nracks = static_cast<int>(std::round(g.U(2, 5) * p.clutter));
  for (int i = 0; i < nracks; ++i) {
    const double L = g.U(2.5, 5), d = 1.0, h = g.U(2.5, 4);
    V2 c;
    if (!free_spot(L, d, 1.8, &c)) continue;
    const int32_t o = g.obj("static_objects", "rack");
    Mesh m;
    for (double x : {-L / 2, L / 2})
      for (double y : {-d / 2, d / 2}) add_box(m, V3(0.08, 0.08, h), translation(x, y, h / 2), g.at(o, Material::kMetal));
    for (double z = 0.15; z < h; z += 1.0) {
      add_box(m, V3(L, d, 0.05), translation(0, 0, z), g.at(o, Material::kWood));
      for (double x = -L / 2 + 0.4; x < L / 2 - 0.3; x += g.U(0.6, 1.0)) {
        const V3 s(g.U(0.3, 0.6), g.U(0.4, 0.8), g.U(0.25, 0.6));
        if (z + s.z() + 0.05 < h) add_box(m, s, translation(x, 0, z + 0.025 + s.z() / 2), g.at(o, Material::kCardboard));
      }
    }
    sc.static_mesh.append(m, translation(c.x(), c.y(), 0));
  }
  const int npal = static_cast<int>(std::round(g.U(2, 5) * p.clutter));
  for (int i = 0; i < npal; ++i) {
    V2 c;
    if (!free_spot(1.2, 1.0, 1.2, &c)) continue;
    const int32_t o = g.obj("static_objects", "pallet");
    add_box(sc.static_mesh, V3(1.2, 1.0, 0.15), translation(c.x(), c.y(), 0.075), g.at(o, Material::kWood));
    const double h = g.U(0.4, 1.4);
    add_box(sc.static_mesh, V3(1.1, 0.9, h), translation(c.x(), c.y(), 0.15 + h / 2), g.at(o, Material::kCardboard));
  }
  // Others: pillars, barrels, a fire extinguisher.
  for (int i = 0; i < 4; ++i) {
    V2 c;
    if (!free_spot(0.6, 0.6, 1.0, &c)) continue;
    const int32_t o = g.obj("others", i == 0 ? "pillar" : "barrel");
    if (i == 0) add_box(sc.static_mesh, V3(0.5, 0.5, H), translation(c.x(), c.y(), H / 2), g.at(o, Material::kConcrete));
    else add_cylinder(sc.static_mesh, 0.3, 0.9, translation(c.x(), c.y(), 0), g.at(o, Material::kMetal), 12);
  }
  sc.description = "industrial/hall " + std::to_string(W).substr(0, 4) + " x " + std::to_string(D).substr(0, 4) + " m";
  const FreeMap fm = FreeMap::build(sc);
  add_special(g, p, fm.inflated(0.35));
  add_walkers(g, p, fm.inflated(0.3), fm.inflated(0.7), "robot", 1.5);
  // Carts: dynamic objects pushed / towed along paths.
  const FreeMap fc = fm.inflated(0.8);
  const auto cr = fc.largest_region_point();
  for (int i = 0; i < p.carts && cr; ++i) {
    const auto reg = fc.reachable(*cr);
    const auto a = fc.random_free(g.rng, &reg), b = fc.random_free(g.rng, &reg);
    if (!a || !b) continue;
    auto pl = fc.plan(*a, *b);
    const int32_t o = g.obj("dynamic_objects", "cart", true);
    SceneObject& ob = sc.objects[o];
    ob.dyn_kind = DynamicKind::kCart;
    ob.motion.points = pl ? *pl : std::vector<V2>{*a};
    ob.motion.speed_mps = g.P(0.25) ? 0.0 : g.U(0.5, 1.2);
    ob.motion.fixed_yaw_rad = g.U(-kPi, kPi);
    ob.motion.start_s = g.U(0, 2 * ob.motion.length());
    if (g.P(0.7)) ob.extra_size = V3(g.U(0.6, 1.0), g.U(0.4, 0.6), g.U(0.3, 0.8));
  }
}

// ---------------------------------------------------------------- outdoor

void gen_outdoor(Gen& g, const SceneParams& p) {
  Scene& sc = g.sc;
  // A street along x: road |y| < 3.5 (surface at -0.15), curbs, sidewalks, grass strips, buildings.
  const double L = g.U(p.size_min_m.x(), p.size_max_m.x());
  const double road = 3.5, curb = 0.2, walk_w = g.U(2.5, 3.5), grass = g.U(1.5, 3.0);
  const double yb = road + curb + walk_w + grass;  // building line
  sc.bounds_lo = V2(0, -yb);
  sc.bounds_hi = V2(L, yb);
  sc.light_dir = Eigen::Vector3f(0.5f, -0.3f, 0.8f).normalized();
  sc.light_strength = 0.8f;
  sc.ambient = 0.35f;
  sc.sky_rgb = Eigen::Vector3f(0.55f, 0.7f, 0.95f);
  const double ext = 60;  // road extends beyond the block so that vehicles drive in and out
  {
    const int32_t r = g.obj("road", "road");
    add_aabb(sc.static_mesh, V3(-ext, -road, -0.3), V3(L + ext, road, -0.15), g.at(r, Material::kAsphalt));
    for (int s : {-1, 1}) {
      const int32_t c = g.obj("curb", "curb");
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? road : -road - curb, -0.3), V3(L + ext, s > 0 ? road + curb : -road, 0.0),
               g.at(c, Material::kConcrete));
      const int32_t w = g.obj("road", "sidewalk");
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? road + curb : -road - curb - walk_w, -0.3),
               V3(L + ext, s > 0 ? road + curb + walk_w : -road - curb, 0.0), g.at(w, Material::kPaving));
      const int32_t gr = g.obj("grass", "grass");
      const double y0 = road + curb + walk_w;
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? y0 : -yb, -0.3), V3(L + ext, s > 0 ? yb : -y0, 0.02), g.at(gr, Material::kGrass));
      // Buildings: a row of blocks of varying width and height.
      for (double x = -20; x < L + 20;) {
        const double bw = g.U(6, 14), bh = g.U(5, 15), bd = g.U(8, 12);
        const int32_t b = g.obj("building", "building");
        add_aabb(sc.static_mesh, V3(x, s > 0 ? yb : -yb - bd, 0), V3(x + bw - 0.3, s > 0 ? yb + bd : -yb, bh),
                 g.at(b, g.P(0.5) ? Material::kConcrete : Material::kPaint));
        x += bw;
      }
    }
  }
  sc.no_walk.push_back({V2(-ext, -road - curb), V2(L + ext, road + curb)});
  auto side_y = [&](int s, double a, double b) { return s * g.U(a, b); };
  // Poles (street lights) along the curbs, trees and shrubs in the grass strips.
  for (int s : {-1, 1})
    for (double x = g.U(2, 6); x < L; x += g.U(10, 16)) {
      const int32_t o = g.obj("pole", "street light");
      const double y = s * (road + curb + 0.4);
      add_cylinder(sc.static_mesh, 0.08, 6.0, translation(x, y, 0), g.at(o, Material::kMetal), 8);
      add_box(sc.static_mesh, V3(0.15, 1.5, 0.1), translation(x, y - s * 0.7, 6.0), g.at(o, Material::kMetal));
    }
  const int ntrees = static_cast<int>(std::round(L / g.U(6, 9)));
  for (int i = 0; i < ntrees; ++i) {
    const int s = g.P(0.5) ? 1 : -1;
    const double x = g.U(1, L - 1), y = s * (road + curb + walk_w + grass / 2);
    const int32_t o = g.obj("tree", "tree");
    const double h = g.U(2.0, 3.5);
    add_cylinder(sc.static_mesh, g.U(0.12, 0.2), h, translation(x, y, 0), g.at(o, Material::kBark), 8);
    add_ellipsoid(sc.static_mesh, V3(g.U(1.2, 2), g.U(1.2, 2), g.U(1.2, 2.2)), translation(x, y, h + 1.0), g.at(o, Material::kFoliage), 7, 12);
  }
  const int nshrub = static_cast<int>(std::round(L / 4 * p.clutter));
  for (int i = 0; i < nshrub; ++i) {
    const int32_t o = g.obj("shrub", "shrub");
    const double x = g.U(0.5, L - 0.5), y = side_y(g.P(0.5) ? 1 : -1, road + curb + walk_w + 0.4, yb - 0.4);
    add_ellipsoid(sc.static_mesh, V3(g.U(0.4, 0.9), g.U(0.4, 0.9), g.U(0.3, 0.7)), translation(x, y, 0.3), g.at(o, Material::kFoliage));
  }
  // Obstacles (cones, bollards, barriers) and others (benches, bins) on the sidewalk edge.
  const int nobs = static_cast<int>(std::round(g.U(4, 8) * p.clutter));
  for (int i = 0; i < nobs; ++i) {
    const int s = g.P(0.5) ? 1 : -1;
    const double x = g.U(1, L - 1), y = s * (road + curb + g.U(0.2, 0.5));
    const int k = g.I(0, 2);
    const int32_t o = g.obj("obstacle", k == 0 ? "cone" : k == 1 ? "bollard" : "barrier");
    if (k == 0) add_cylinder(sc.static_mesh, 0.15, 0.5, translation(x, y, 0), g.at(o, Material::kPlastic), 8);
    else if (k == 1) add_cylinder(sc.static_mesh, 0.1, 0.9, translation(x, y, 0), g.at(o, Material::kMetal), 8);
    else add_box(sc.static_mesh, V3(1.5, 0.2, 1.0), translation(x, y, 0.5), g.at(o, Material::kPlastic));
  }
  for (int i = 0; i < 4; ++i) {
    const int s = i % 2 ? 1 : -1;
    const double x = g.U(1, L - 1), y = s * (road + curb + walk_w - 0.4);
    const int32_t o = g.obj("others", i < 2 ? "bench" : "bin");
    if (i < 2) add_box(sc.static_mesh, V3(1.6, 0.5, 0.45), translation(x, y, 0.225), g.at(o, Material::kWood));
    else add_cylinder(sc.static_mesh, 0.3, 1.0, translation(x, y, 0), g.at(o, Material::kPlastic), 10);
  }
  // Vehicles: parked along the curb or driving in a lane (paths far beyond the block).
  for (int i = 0; i < p.vehicles; ++i) {
    const int32_t o = g.obj("vehicle", "car", true);
    SceneObject& ob = sc.objects[o];
    ob.dyn_kind = DynamicKind::kVehicle;
    ob.scale = g.U(0.9, 1.1);
    const bool parked = i % 2 == 0;
    const int s = g.P(0.5) ? 1 : -1;
    if (parked) {
      ob.motion.points = {V2(g.U(3, L - 3), s * (road - 1.1))};
      ob.motion.fixed_yaw_rad = s > 0 ? 0 : kPi;
    } else {
      const double y = s * road / 2;
      ob.motion.points = s > 0 ? std::vector<V2>{V2(-ext, y), V2(L + ext, y)} : std::vector<V2>{V2(L + ext, y), V2(-ext, y)};
      ob.motion.speed_mps = g.U(4, 9);
      ob.motion.start_s = g.U(0, L + 2 * ext);
    }
  }
  for (int i = 0; i < p.bicycles; ++i) {
    const int32_t o = g.obj("bicycle", "bicycle", true);
    SceneObject& ob = sc.objects[o];
    ob.dyn_kind = DynamicKind::kBicycle;
    const int s = g.P(0.5) ? 1 : -1;
    if (i % 2 == 1) {  // parked on the sidewalk
      ob.motion.points = {V2(g.U(2, L - 2), s * (road + curb + 0.6))};
      ob.motion.fixed_yaw_rad = g.U(-0.3, 0.3);
    } else {
      const double y = s * (road - 0.6);
      ob.motion.points = s > 0 ? std::vector<V2>{V2(-ext, y), V2(L + ext, y)} : std::vector<V2>{V2(L + ext, y), V2(-ext, y)};
      ob.motion.speed_mps = g.U(3, 5);
      ob.motion.start_s = g.U(0, L + 2 * ext);
    }
  }
  sc.description = "outdoor/street " + std::to_string(L).substr(0, 4) + " m";
  const FreeMap fm = FreeMap::build(sc);
  add_special(g, p, fm.inflated(0.35));
  SceneParams q = p;
  q.robots = 0;  // the outdoor class set has no robot class
  add_walkers(g, q, fm.inflated(0.3), fm.inflated(0.4), "pedestrian", 1.0);
}

}  // namespace

SceneParams SceneParams::from_config(const ConfigNode& n, const std::string& scene_type) {
  SceneParams p;
  p.type = scene_type;
  if (scene_type == "industrial") {
    p.size_min_m = V2(20, 15);
    p.size_max_m = V2(30, 22);
    p.pedestrians = 3;
    p.robots = 2;
  } else if (scene_type == "outdoor") {
    p.size_min_m = V2(40, 0);
    p.size_max_m = V2(60, 0);
  } else if (scene_type != "home") {
    n.fail("unknown scene type '" + scene_type + "' (expected home, industrial or outdoor)");
  }
  auto v2 = [&](const char* k, V2& v) {
    if (!n.has(k)) return;
    const auto x = n.get<std::vector<double>>(k);
    if (x.size() != 2 || !(x[0] > 0 && x[1] >= 0 && x[0] < 500 && x[1] < 500)) n.fail_key(k, "expected [x, y] in metres, positive");
    v = V2(x[0], x[1]);
  };
  v2("size_min_m", p.size_min_m);
  v2("size_max_m", p.size_max_m);
  auto cnt = [&](const char* k, int& v) {
    v = n.get<int>(k, v);
    if (v < 0 || v > 200) n.fail_key(k, "expected a count in [0, 200]");
  };
  cnt("pedestrians", p.pedestrians);
  cnt("special_postures", p.special_postures);
  cnt("robots", p.robots);
  cnt("carts", p.carts);
  cnt("vehicles", p.vehicles);
  cnt("bicycles", p.bicycles);
  p.clutter = n.get<double>("clutter", p.clutter);
  if (!(p.clutter >= 0 && p.clutter <= 5)) n.fail_key("clutter", "expected a factor in [0, 5]");
  n.finish();
  if ((p.size_max_m.array() < p.size_min_m.array()).any()) n.fail_key("size_max_m", "must not be smaller than size_min_m");
  if (scene_type == "home" && (p.size_min_m.x() < 7 || p.size_min_m.y() < 6))
    n.fail_key("size_min_m", "a home needs at least 7 x 6 m for four rooms and a corridor");
  if (scene_type == "industrial" && (p.size_min_m.x() < 12 || p.size_min_m.y() < 10))
    n.fail_key("size_min_m", "an industrial hall needs at least 12 x 10 m");
  if (scene_type == "outdoor" && p.size_min_m.x() < 20) n.fail_key("size_min_m", "a street block needs at least 20 m");
  return p;
}

Scene generate_scene(const SceneParams& p, const ClassSet& classes, uint64_t seed) {
  Scene sc;
  sc.type = p.type;
  sc.classes = classes;
  Gen g(sc, seed);
  if (p.type == "home") gen_home(g, p);
  else if (p.type == "industrial") gen_industrial(g, p);
  else if (p.type == "outdoor") gen_outdoor(g, p);
  else throw InputError("scene type '" + p.type + "' is not one of home, industrial, outdoor");
  return sc;
}

}  // namespace hocc::sim
