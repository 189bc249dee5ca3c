// Building blocks shared by the procedural scene generators (data/sim/gen_*.cpp): the random
// source, furniture, walls with openings and the dynamic objects. Internal to hocc_sim; the
// public entry point is generate_scene() (data/sim/scene.h).
//
// Units: metres and radians. Frames: "scene" is the world frame of the generated scene (z up,
// floor at z = 0); a furniture item's local frame has its origin on the floor at the footprint
// centre with +x its front, facing away from the wall.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "data/sim/scene.h"
#include "data/sim/walk.h"

namespace hocc::sim::gen {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
/// Pose on the floor: (x, y) in the scene, yaw about +z.
inline Transform pose2(double x, double y, double yaw) { return translation(x, y, 0) * rot_z(yaw); }

/// The generator's state: the scene being built, its one random source (every draw in a fixed
/// order, so that a seed gives one scene) and the footprints taken so far.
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
  Attr at(int32_t o, Material m, bool shadow = true) { return Attr{sc.objects[o].class_id, m, o, shadow}; }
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
      if (f.lo.x() < t.hi.x() + gap && t.lo.x() < f.hi.x() + gap && f.lo.y() < t.hi.y() + gap &&
          t.lo.y() < f.hi.y() + gap)
        return true;
    return false;
  }
};

/// Footprint of a local box (depth along x, width along y) at pose (x, y, yaw multiple of 90 deg).
Footprint footprint(double x, double y, double yaw, double depth, double width);

// Furniture, built in the local frame and placed at T (scene from local); `o` is the object id.
void chair(Gen& g, const Transform& T, int32_t o);
/// A table L x W (x, y) and H high.
void table(Gen& g, const Transform& T, int32_t o, double L, double W, double H = 0.75);
void small_object(Gen& g, const Transform& T);
void plant(Gen& g, const Transform& T);
void lamp(Gen& g, const Transform& T);

struct Item {
  std::string kind;
  double depth, width;
};

/// Builds a wall-standing item (it.kind: sofa, cabinet, wardrobe, bookshelf, counter, bed, desk,
/// ...) in its local frame and places it at T; an unknown kind builds nothing.
void build_item(Gen& g, const Item& it, const Transform& T);

struct Opening {
  double s0, s1;  // along the wall, metres from its start
  double z0, z1;
  int type;  // 0 = open doorway with a door leaf swung open, 1 = closed door, 2 = window
  int side;  // +1 / -1: which side an open door leaf swings to (normal direction)
};

/// A straight wall from `a` along +x (axis 0) or +y (axis 1), with openings; builds the wall
/// pieces (class wall) and the fills (door, window).
void wall(Gen& g, V2 a, int axis, double len, double thick, double H, std::vector<Opening> ops, Material mat);
/// `count` windows spread along an exterior wall of length `len`.
std::vector<Opening> windows(Gen& g, double len, int count);

/// Pedestrians on paths through the largest free region of fm_person and robots (class
/// robot_class, scaled by robot_scale) on paths of fm_robot.
void add_walkers(Gen& g, const SceneParams& p, const FreeMap& fm_person, const FreeMap& fm_robot,
                 const std::string& robot_class, double robot_scale);
/// Special postures: sitting on a (new) chair, bending over a box on the floor, carrying a box.
void add_special(Gen& g, const SceneParams& p, const FreeMap& fm);

// The three scene types (data/sim/gen_home.cpp, gen_industrial.cpp, gen_outdoor.cpp).
void gen_home(Gen& g, const SceneParams& p);
void gen_industrial(Gen& g, const SceneParams& p);
void gen_outdoor(Gen& g, const SceneParams& p);

}  // namespace hocc::sim::gen
