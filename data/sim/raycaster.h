// Embree ray casting over a scene's static mesh (built once per clip) and its dynamic objects
// (rebuilt per frame). Rays, hits and normals are in the scene frame (data/sim/scene.h), metres.
//
// The robot's own body (data/sim/ego_body.h) is a third, optional scene that moves within a
// frame: key frames of its mesh over a time span, linearly interpolated at each ray's time
// (Embree motion blur), so that each LiDAR column sees the body where it was at its capture time.
// Ray times are seconds relative to the frame (0 = the frame time, what the cameras use).
//
// Visibility masks: every geometry is visible to primary rays (mask bit 1); only shadow casters
// (not ceilings, not glass) carry bit 2, which shadow rays test. (Debian's Embree is built with
// ray masks on, so every ray sets a mask explicitly.)
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "data/sim/scene.h"

namespace hocc::sim {

struct Hit {
  float t = 0;                      ///< distance along the (unit) ray, metres; < 0 when nothing hit
  Eigen::Vector3f normal{0, 0, 1};  ///< unit geometric normal, flipped to face the ray
  int32_t triangle = -1;            ///< index in the static or dynamic mesh
  bool dynamic = false;
  uint8_t class_id = 0;
  uint8_t material = 0;
  int32_t object = -1;  ///< index into Scene::objects
  bool body = false;    ///< the robot's own body (class_id kEgoBodyLabel, object -1)
  bool hit() const { return t >= 0; }
};

class RayCaster {
 public:
  RayCaster();
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// Builds the static BVH (copies the mesh's attributes).
  void set_static(const Mesh& mesh);
  /// Replaces the dynamic geometry (e.g. Scene::dynamic_mesh(t)).
  void set_dynamic(const Mesh& mesh);
  /// Replaces the robot's body: `keyframes` (scene frame, same triangles and attributes in each)
  /// posed at times evenly spaced over [t0_s, t1_s] (s from the frame; one key frame: static).
  /// An empty list removes it (the caster then behaves exactly as without a body).
  void set_body(const std::vector<Mesh>& keyframes, double t0_s, double t1_s);
  bool has_body() const { return !body_.triangles.empty(); }

  /// Nearest hits of n rays (origins, unit directions) in [tnear, tfar]; packets of 16.
  /// `coherent`: rays of neighbouring pixels (camera tiles) rather than scattered rays.
  /// `times_s`: per-ray time for the body (s from the frame; nullptr: all at 0).
  void intersect(size_t n, const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, float tnear, float tfar,
                 Hit* hits, bool coherent, const float* times_s = nullptr) const;
  /// Same with per-ray tnear (used to continue rays through glass).
  void intersect1(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar, Hit* hit,
                  float time_s = 0) const;
  /// occluded[i] = 1 when a shadow caster lies on ray i within (tnear, tfar); the body at time 0.
  void occluded(size_t n, const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, float tnear, float tfar,
                uint8_t* occluded) const;

  const Mesh& static_mesh() const { return static_; }
  const Mesh& dynamic_mesh() const { return dynamic_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Mesh static_, dynamic_, body_;  ///< body_: the first key frame (attributes)
  double body_t0_ = 0, body_t1_ = 0;
  Eigen::Vector3f body_lo_{0, 0, 0}, body_hi_{0, 0, 0};              ///< bounds of every key frame (scene frame)
  Eigen::Vector3f body_frame_lo_{0, 0, 0}, body_frame_hi_{0, 0, 0};  ///< bounds at time 0
  /// Whether the ray can meet the body's bounds (`frame`: at time 0) within [tnear, tfar] (slab
  /// test): most rays point away from the body, and this is far cheaper than a traversal.
  bool may_hit_body(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar, bool frame) const;
  enum class Source { kStatic, kDynamic, kBody };
  void fill(Hit* h, unsigned geom, unsigned prim, float t, const Eigen::Vector3f& ng, const Eigen::Vector3f& dir,
            Source src) const;
  /// A ray time (s from the frame) as Embree's [0, 1] over the body's key frames.
  float body_time(float time_s) const;
};

}  // namespace hocc::sim
