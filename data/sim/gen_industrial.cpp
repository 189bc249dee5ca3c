// The industrial generator: a hall with racks, machines, carts and robots.
#include <algorithm>
#include <cmath>

#include "data/sim/gen_parts.h"

namespace hocc::sim::gen {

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
    add_aabb(sc.static_mesh, V3(-0.2, -0.2, H), V3(W + 0.2, D + 0.2, H + 0.2),
             Attr{sc.objects[c].class_id, Material::kMetal, c, false});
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
      for (double y : {-w / 2 + 0.05, w / 2 - 0.05})
        add_box(m, V3(0.06, 0.06, 0.78), translation(x, y, 0.39), g.at(o, Material::kMetal));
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
      for (double y : {-d / 2, d / 2})
        add_box(m, V3(0.08, 0.08, h), translation(x, y, h / 2), g.at(o, Material::kMetal));
    for (double z = 0.15; z < h; z += 1.0) {
      add_box(m, V3(L, d, 0.05), translation(0, 0, z), g.at(o, Material::kWood));
      for (double x = -L / 2 + 0.4; x < L / 2 - 0.3; x += g.U(0.6, 1.0)) {
        const V3 s(g.U(0.3, 0.6), g.U(0.4, 0.8), g.U(0.25, 0.6));
        if (z + s.z() + 0.05 < h)
          add_box(m, s, translation(x, 0, z + 0.025 + s.z() / 2), g.at(o, Material::kCardboard));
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
    if (i == 0)
      add_box(sc.static_mesh, V3(0.5, 0.5, H), translation(c.x(), c.y(), H / 2), g.at(o, Material::kConcrete));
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

}  // namespace hocc::sim::gen
