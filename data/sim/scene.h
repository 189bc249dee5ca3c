// Procedural scenes for the sensor simulator: triangle meshes with a class, an object and a
// material per triangle, static geometry plus dynamic objects that move over time.
//
// Frames: a scene is built in its own "scene" frame (z up, floor / ground at z = 0, metres). A
// clip's world frame (transform.h: origin where the clip starts) is the scene frame moved so that
// the first ego pose is the origin with yaw 0: see SimClip::T_world_from_scene (data/sim/simulator.h).
// Dynamic objects are posed as a function of time t (seconds from the start of the clip).
//
// Every triangle carries: class_id (of the scene's class set), object (index into Scene::objects,
// each object has a unique instance id > 0 and, when dynamic, is the Box::id of its boxes) and a
// material that drives the procedural appearance and the LiDAR reflectivity.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/classset.h"
#include "core/transform.h"

namespace hocc {
class ConfigNode;
struct Box;
}  // namespace hocc

namespace hocc::sim {

/// Surface materials: appearance in images and reflectivity for the LiDAR.
enum class Material : uint8_t {
  kPaint,
  kWood,
  kTiles,
  kGlass,
  kFabric,
  kFoliage,
  kMetal,
  kPlastic,
  kSkin,
  kAsphalt,
  kConcrete,
  kGrass,
  kBark,
  kScreen,
  kCeramic,
  kCardboard,
  kRubber,
  kPaving,
  kCount
};
/// LiDAR reflectivity (0..1) of a material at normal incidence.
float material_reflectivity(Material m);
const char* material_name(Material m);

/// A triangle soup with per-triangle attributes.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;   ///< metres, in the frame the mesh is expressed in
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside
  std::vector<uint8_t> class_id;           ///< per triangle
  std::vector<uint8_t> material;           ///< per triangle (Material)
  std::vector<int32_t> object;             ///< per triangle: index into Scene::objects
  std::vector<uint8_t> casts_shadow;       ///< per triangle: 0 for ceilings and glass

  size_t num_triangles() const { return triangles.size(); }
  void clear();
  /// Appends `m` with its vertices mapped through T.
  void append(const Mesh& m, const Transform& T = Transform::Identity());
};

/// Attributes given to the triangles a primitive builder adds.
struct Attr {
  uint8_t class_id = 0;
  Material material = Material::kPaint;
  int32_t object = 0;
  bool casts_shadow = true;
};

/// Primitive builders; all append to `mesh`, shapes are given in the frame `T` maps from
/// (T = pose of the primitive in the mesh's frame), metres.
/// Box of `size` (x, y, z) centred on T's origin.
void add_box(Mesh& mesh, const Eigen::Vector3d& size, const Transform& T, const Attr& a);
/// Axis-aligned box from corner lo to corner hi (mesh frame).
void add_aabb(Mesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Attr& a);
/// Cylinder along T's z from z = 0 to z = height, with caps; `segments` around.
void add_cylinder(Mesh& mesh, double radius, double height, const Transform& T, const Attr& a, int segments = 12);
/// Ellipsoid with semi-axes `radii` centred on T's origin.
void add_ellipsoid(Mesh& mesh, const Eigen::Vector3d& radii, const Transform& T, const Attr& a, int rings = 6,
                   int segments = 10);

/// What a dynamic object is, which decides its shape and how it moves.
enum class DynamicKind : uint8_t { kPedestrian, kRobot, kCart, kVehicle, kBicycle };
/// Pedestrian postures; all but kWalking are "special postures" (the box also holds other objects).
enum class Posture : uint8_t { kWalking, kStanding, kSitting, kBending, kCarrying };

/// A path in the scene's xy plane (z = floor) followed back and forth at constant speed.
struct PathMotion {
  std::vector<Eigen::Vector2d> points;  ///< polyline, scene frame, metres (one point = stationary)
  double speed_mps = 0;                 ///< along the path
  double start_s = 0;                   ///< arc length at t = 0 (ping-pong parameter)
  double fixed_yaw_rad = 0;             ///< heading when stationary
  /// Position (scene xy) and heading (rad about z) at time t; heading smoothed over 0.3 m.
  void pose_at(double t, Eigen::Vector2d* xy, double* yaw_rad) const;
  double length() const;
};

struct SceneObject {
  int32_t instance_id = 0;  ///< > 0, unique in the scene
  uint8_t class_id = 0;     ///< main class (pedestrian for a person with a carried box)
  bool dynamic = false;
  std::string kind;              ///< free text ("chair", "pedestrian", ...)
  uint32_t appearance_seed = 0;  ///< per-instance colour variation
  // Dynamic objects only:
  DynamicKind dyn_kind = DynamicKind::kPedestrian;
  Posture posture = Posture::kWalking;
  PathMotion motion;
  double scale = 1.0;                                 ///< body size factor (pedestrians), object size factor
  int32_t support_object = -1;                        ///< a static object inside this one's box (the chair of a sitter)
  std::vector<Eigen::Vector3d> support_points_scene;  ///< its bounding corners, scene frame
  Eigen::Vector3d extra_size{0, 0, 0};                ///< carried box / cart load size, metres
};

/// A static object's footprint for free-space maps and placement (scene frame, metres).
struct Footprint {
  Eigen::Vector2d lo, hi;
};

class Scene {
 public:
  std::string type;         ///< home | industrial | outdoor | custom
  std::string description;  ///< e.g. "home/apartment 12.3 x 9.1 m, 4 rooms"
  ClassSet classes;
  Mesh static_mesh;                  ///< scene frame
  std::vector<SceneObject> objects;  ///< index = Mesh::object
  /// Region the walker may use (scene xy, metres) and the static obstacles' bounding boxes in it.
  Eigen::Vector2d bounds_lo{0, 0}, bounds_hi{0, 0};
  /// Cells that no walker may enter even though nothing stands there (roads): scene xy boxes.
  std::vector<Footprint> no_walk;
  /// Sky / background colour of rays that hit nothing (linear RGB 0..1); indoor scenes are closed.
  Eigen::Vector3f sky_rgb{0.6f, 0.75f, 0.95f};
  /// Direction towards the key light in the scene frame (unit), and light strengths.
  Eigen::Vector3f light_dir{0.3f, 0.2f, 0.93f};
  float light_strength = 0.75f, ambient = 0.35f;

  /// Adds an object record and returns its index (the `object` attribute of its triangles).
  int32_t add_object(uint8_t class_id, const std::string& kind, bool dynamic, uint32_t appearance_seed);
  /// Class id of a class name of the scene's class set (InputError when missing).
  uint8_t cls(const std::string& name) const { return classes.id_of(name); }

  /// Mesh of every dynamic object at time t, in the scene frame.
  Mesh dynamic_mesh(double t) const;
  /// Mesh of one dynamic object at time t in its own box-aligned local frame (x heading, z up,
  /// origin on the floor under its centre), and its pose in the scene frame.
  Mesh object_local_mesh(int32_t object, double t, Transform* T_scene_from_local) const;
  /// 3D boxes of the dynamic objects at time t, in the frame given by T_frame_from_scene
  /// (e.g. the ego frame); boxes are the tight bounds of the object's triangles (plus what a
  /// special posture holds: the chair of a sitter) grown by `margin_m`.
  std::vector<Box> boxes(double t, const Transform& T_frame_from_scene, double margin_m = 0.02) const;
};

/// Points sampled on mesh surfaces with their labels.
struct SurfaceSamples {
  std::vector<Eigen::Vector3f> xyz_m;
  std::vector<uint8_t> label;     ///< class id
  std::vector<int32_t> instance;  ///< Box::id of a dynamic object, 0 for static surfaces
  size_t size() const { return xyz_m.size(); }
};

/// Samples every triangle of `mesh` on a regular barycentric lattice whose spacing along each
/// edge is at most `spacing_m` (so points are at most spacing_m apart on every surface), maps the
/// points through T_out_from_mesh and keeps those inside [lo, hi] of the output frame (when
/// given). Deterministic. Instance = objects[object].instance_id for dynamic objects, else 0.
void sample_surfaces(const Mesh& mesh, const std::vector<SceneObject>& objects, double spacing_m,
                     const Transform& T_out_from_mesh, SurfaceSamples* out,
                     const std::optional<Eigen::AlignedBox3d>& crop = std::nullopt);

/// Scene generator parameters; the `scene:` map of a data config (documented in docs/SIMULATOR.md).
struct SceneParams {
  std::string type = "home";  ///< home | industrial | outdoor
  // Sizes (home: apartment footprint, industrial: hall, outdoor: street block), metres.
  Eigen::Vector2d size_min_m{10, 8}, size_max_m{14, 11};
  int pedestrians = 3;       ///< walking pedestrians (some carry boxes)
  int special_postures = 1;  ///< sitting / bending / carrying pedestrians on top
  int robots = 1;            ///< other robots (AGVs in industrial)
  int carts = 2;             ///< industrial carts
  int vehicles = 4;          ///< outdoor: parked + driving
  int bicycles = 2;          ///< outdoor
  double clutter = 1.0;      ///< scales small objects / boxes / shrubs
  static SceneParams from_config(const ConfigNode& node, const std::string& scene_type);
};

/// Builds a procedural scene of `params.type` with the class ids of `classes` (which must hold the
/// class names the generator uses; InputError otherwise). Deterministic in `seed`.
Scene generate_scene(const SceneParams& params, const ClassSet& classes, uint64_t seed);

}  // namespace hocc::sim
