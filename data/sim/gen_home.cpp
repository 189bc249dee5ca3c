// The home generator: an apartment of rooms off a corridor, furnished along the walls.
#include <algorithm>
#include <cmath>

#include "data/sim/gen_parts.h"

namespace hocc::sim::gen {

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

  struct Room {
    V2 lo, hi;
    std::string type;
  };
  std::vector<Room> rooms = {{V2(0, 0), V2(xs, yc), ""},
                             {V2(xs, 0), V2(W, yc), ""},
                             {V2(0, yc + cw), V2(xn, D), ""},
                             {V2(xn, yc + cw), V2(W, D), ""}};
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
  for (const auto& r : rooms)
    floor(r.lo, r.hi, r.type == "kitchen" ? Material::kTiles : g.P(0.5) ? Material::kWood : Material::kTiles);
  floor(V2(0, yc), V2(W, yc + cw), Material::kTiles);
  {
    const int32_t c = g.obj("wall", "ceiling");
    add_aabb(sc.static_mesh, V3(-0.2, -0.2, H), V3(W + 0.2, D + 0.2, H + 0.1),
             Attr{sc.objects[c].class_id, Material::kPaint, c, false});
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
      add_ellipsoid(sc.static_mesh, V3(1.2, 1.2, 1.6),
                    translation(W / 2 + r * std::cos(ang), D / 2 + r * std::sin(ang), 1.2),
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
      if (f.lo.x() < r.lo.x() || f.lo.y() < r.lo.y() || f.hi.x() > r.hi.x() || f.hi.y() > r.hi.y() ||
          g.overlaps(f, 0.3))
        continue;
      g.taken.push_back(f);
      const int32_t t = g.obj("table", "table");
      table(g, pose2(x, y, 0), t, L, Wd);
      for (int c = 0; c < chairs; ++c) {
        const int32_t ch = g.obj("chair", "chair");
        const double cx = x + (c % 2 ? 1 : -1) * L / 4, sgn = c < 2 ? 1 : -1;
        chair(g, pose2(cx, y + sgn * (Wd / 2 + 0.2), sgn > 0 ? -kPi / 2 : kPi / 2), ch);
      }
      const int n = static_cast<int>(std::round(g.U(1, 3) * p.clutter));
      for (int k = 0; k < n; ++k)
        small_object(g, translation(x + g.U(-L / 2 + 0.1, L / 2 - 0.1), y + g.U(-Wd / 2 + 0.1, Wd / 2 - 0.1), 0.75) *
                            rot_z(g.U(0, kPi)));
      return;
    }
  };
  for (const auto& r : rooms) {
    std::vector<Item> items;
    if (r.type == "living") {
      items = {{"sofa", 0.9, g.U(1.6, 2.2)},
               {"cabinet", 0.45, g.U(1.2, 1.8)},
               {"plant", 0.5, 0.5},
               {"lamp", 0.4, 0.4},
               {"bookshelf", 0.35, 0.9}};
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

}  // namespace hocc::sim::gen
