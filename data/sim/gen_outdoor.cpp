// The outdoor generator: a street block with sidewalks, vehicles and bicycles.
#include <algorithm>
#include <cmath>

#include "data/sim/gen_parts.h"

namespace hocc::sim::gen {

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
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? road : -road - curb, -0.3),
               V3(L + ext, s > 0 ? road + curb : -road, 0.0), g.at(c, Material::kConcrete));
      const int32_t w = g.obj("road", "sidewalk");
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? road + curb : -road - curb - walk_w, -0.3),
               V3(L + ext, s > 0 ? road + curb + walk_w : -road - curb, 0.0), g.at(w, Material::kPaving));
      const int32_t gr = g.obj("grass", "grass");
      const double y0 = road + curb + walk_w;
      add_aabb(sc.static_mesh, V3(-ext, s > 0 ? y0 : -yb, -0.3), V3(L + ext, s > 0 ? yb : -y0, 0.02),
               g.at(gr, Material::kGrass));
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
    add_ellipsoid(sc.static_mesh, V3(g.U(1.2, 2), g.U(1.2, 2), g.U(1.2, 2.2)), translation(x, y, h + 1.0),
                  g.at(o, Material::kFoliage), 7, 12);
  }
  const int nshrub = static_cast<int>(std::round(L / 4 * p.clutter));
  for (int i = 0; i < nshrub; ++i) {
    const int32_t o = g.obj("shrub", "shrub");
    const double x = g.U(0.5, L - 0.5), y = side_y(g.P(0.5) ? 1 : -1, road + curb + walk_w + 0.4, yb - 0.4);
    add_ellipsoid(sc.static_mesh, V3(g.U(0.4, 0.9), g.U(0.4, 0.9), g.U(0.3, 0.7)), translation(x, y, 0.3),
                  g.at(o, Material::kFoliage));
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
      ob.motion.points =
          s > 0 ? std::vector<V2>{V2(-ext, y), V2(L + ext, y)} : std::vector<V2>{V2(L + ext, y), V2(-ext, y)};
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
      ob.motion.points =
          s > 0 ? std::vector<V2>{V2(-ext, y), V2(L + ext, y)} : std::vector<V2>{V2(L + ext, y), V2(-ext, y)};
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

}  // namespace hocc::sim::gen
