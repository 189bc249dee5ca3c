// Embree ray casting over a scene's static mesh (built once per clip) and its dynamic objects
// (rebuilt per frame). Rays, hits and normals are in the scene frame (data/sim/scene.h), metres.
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

/// Runs f(i) for i in [0, n) on all hardware threads (chunks of `grain`); results must depend
/// only on i (so output does not depend on scheduling).
void parallel_for(size_t n, size_t grain, const std::function<void(size_t begin, size_t end)>& f);

struct Hit {
  float t = 0;                      ///< distance along the (unit) ray, metres; < 0 when nothing hit
  Eigen::Vector3f normal{0, 0, 1};  ///< unit geometric normal, flipped to face the ray
  int32_t triangle = -1;            ///< index in the static or dynamic mesh
  bool dynamic = false;
  uint8_t class_id = 0;
  uint8_t material = 0;
  int32_t object = -1;              ///< index into Scene::objects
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

  /// Nearest hits of n rays (origins, unit directions) in [tnear, tfar]; packets of 16.
  /// `coherent`: rays of neighbouring pixels (camera tiles) rather than scattered rays.
  void intersect(size_t n, const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, float tnear, float tfar,
                 Hit* hits, bool coherent) const;
  /// Same with per-ray tnear (used to continue rays through glass).
  void intersect1(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar, Hit* hit) const;
  /// occluded[i] = 1 when a shadow caster lies on ray i within (tnear, tfar).
  void occluded(size_t n, const Eigen::Vector3f* origins, const Eigen::Vector3f* dirs, float tnear, float tfar,
                uint8_t* occluded) const;

  const Mesh& static_mesh() const { return static_; }
  const Mesh& dynamic_mesh() const { return dynamic_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Mesh static_, dynamic_;
  void fill(Hit* h, unsigned geom, unsigned prim, float t, const Eigen::Vector3f& ng, const Eigen::Vector3f& dir,
            bool dyn) const;
};

}  // namespace hocc::sim
