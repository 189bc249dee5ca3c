// Procedural scene generators: home (apartment), industrial (hall), outdoor (street); the scene
// parameters and the dispatch to each type's generator (data/sim/gen_*.cpp).
//
// Each generator lays out static geometry first, then builds the free-space map of the walker
// and uses it to give dynamic objects collision-free paths. All randomness comes from one
// std::mt19937_64 seeded with the scene seed, consumed in a fixed order.
#include <algorithm>
#include <cmath>

#include "core/config.h"
#include "core/error.h"
#include "data/sim/gen_parts.h"
#include "data/sim/scene.h"

namespace hocc::sim {

using gen::V2;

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
    if (x.size() != 2 || !(x[0] > 0 && x[1] >= 0 && x[0] < 500 && x[1] < 500))
      n.fail_key(k, "expected [x, y] in metres, positive");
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
  if ((p.size_max_m.array() < p.size_min_m.array()).any())
    n.fail_key("size_max_m", "must not be smaller than size_min_m");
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
  gen::Gen g(sc, seed);
  if (p.type == "home") gen::gen_home(g, p);
  else if (p.type == "industrial") gen::gen_industrial(g, p);
  else if (p.type == "outdoor") gen::gen_outdoor(g, p);
  else throw InputError("scene type '" + p.type + "' is not one of home, industrial, outdoor");
  return sc;
}

}  // namespace hocc::sim