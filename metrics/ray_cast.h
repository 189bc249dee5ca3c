// Exact CPU ray casting for RayIoU (spec metrics.md sections 2.1 - 2.3).
//
// This reproduces SparseOcc's `render_forward_cuda_kernel` (phase "test", also used unchanged by
// the CVPR 2024 challenge) bit for bit: the same float32 inputs, double arithmetic in the same
// operation order, `(int)` truncation toward zero, strict `<` tie rules, MAX_STEP = 1000, and the
// FMA contraction nvcc applies to the length of the direction vector (optional). The fast path
// (cast_rays / cast_rays_pair) stops at the first occupied voxel (the kernel's result is the first
// occupied voxel of the path, so stopping there is exact), traverses a ray once for both the
// ground-truth and the predicted grid, and runs on several threads; cast_rays_reference is a plain
// port of the kernel (full path, alpha compositing included) kept for tests and benchmarks.
//
// Frames and units: origins and ray directions are in the ego frame (metres, unit vectors); the
// grid is a core GridSpec (x-major storage, see core/grid.h). Depths are metres along the ray
// from the origin to the EXIT face of the first occupied voxel (the kernel's convention).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/grid.h"
#include "core/transform.h"

namespace hocc::metrics {

/// Precision of the origin -> voxel-coordinate conversion.
enum class OriginPrecision {
  kFloat64,  ///< SparseOcc ray_metrics.py and OccNet training-time eval: origin float64 (default)
  kFloat32,  ///< OccNet tools/ray_iou/ray_casting.py: origin cast to float32, float32 arithmetic
};

struct RayCastOptions {
  OriginPrecision origin_precision = OriginPrecision::kFloat64;
  /// Emulate nvcc's FMA contraction of rx*rx + ry*ry + rz*rz (fma(rz,rz,fma(ry,ry,rx*rx))).
  bool fma_length = true;
  int max_step = 1000;  ///< the kernel's MAX_STEP
  /// Worker threads for the fast path (1 = the calling thread only; 0 = hardware concurrency).
  int threads = 0;
  /// Fast path only: use the SIMD kernel when the CPU has AVX2 + FMA (4 rays per vector) or
  /// AVX-512F (8 rays per vector). Same rows as the scalar fast path; false forces the scalar
  /// traversal (tests, benchmarks).
  bool simd = true;
  /// With simd: prefer the AVX-512 kernel where available (false: the AVX2 kernel).
  bool avx512 = true;
};

/// A set of ray directions, the same for every origin and sample (unit vectors, ego frame,
/// stored as float32 like the reference).
struct RayPattern {
  std::string name;
  std::vector<Eigen::Vector3f> dirs;

  /// SparseOcc's synthetic pattern (section 2.2): 39 pitches x 360 azimuths = 14040 rays.
  static RayPattern sparseocc();
  /// Pitch-major grid of directions (cos p cos a, cos p sin a, sin p); radians.
  static RayPattern from_angles(const std::string& name, const std::vector<double>& pitches_rad,
                                const std::vector<double>& azimuths_rad);
  /// A spinning LiDAR's beams: elevations (degrees, one per beam) x azimuths 0, step, ... < 360.
  static RayPattern lidar_beams(const std::string& name, const std::vector<double>& elevations_deg,
                                double azimuth_step_deg);
};

/// The result of one ray on one grid.
struct RayHit {
  uint32_t voxel = 0;   ///< flat x-major index of the hit voxel (0 = voxel (0,0,0) when not entered)
  float depth_m = 0.f;  ///< float32(float32(exit distance in voxels) * float32(voxel)); -voxel if never entered
  uint8_t label = 0;    ///< semantics at `voxel` (free id when the ray leaves the grid without a hit)
  uint8_t entered = 0;  ///< 1 if the ray entered the grid
};

/// Voxel-space set-up of one ray, exactly as the kernel computes it.
struct RaySetup {
  double o[3];  ///< origin in voxel units (float32 values)
  double d[3];  ///< unit direction (double)
  int v[3];     ///< starting voxel ((int) truncation of o)
  int step[3];
  double t_max[3];
  double t_delta[3];
};

/// Computes the set-up of a ray from an origin (ego frame, m) and a float32 direction.
RaySetup setup_ray(const GridSpec& grid, const Eigen::Vector3d& origin_m, const Eigen::Vector3f& dir,
                   const RayCastOptions& opt);

/// Plain single-threaded port of the reference kernel (full traversal, path arrays, alpha
/// compositing as in dvr.cu). `sem` is X*Y*Z x-major; voxels are occupied when sem != free_id.
/// Output rows are origin-major: hits[t * dirs + r].
std::vector<RayHit> cast_rays_reference(const GridSpec& grid, const uint8_t* sem, uint8_t free_id,
                                        const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern,
                                        const RayCastOptions& opt = {});

/// Fast exact casting of one grid (same rows as cast_rays_reference).
std::vector<RayHit> cast_rays(const GridSpec& grid, const uint8_t* sem, uint8_t free_id,
                              const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern,
                              const RayCastOptions& opt = {});

/// Fast exact casting of a ground-truth and a predicted grid along the same rays (one traversal
/// serves both). `out_gt` / `out_pred` are resized to origins * dirs rows.
void cast_rays_pair(const GridSpec& grid, const uint8_t* sem_gt, const uint8_t* sem_pred, uint8_t free_id,
                    const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern, const RayCastOptions& opt,
                    std::vector<RayHit>& out_gt, std::vector<RayHit>& out_pred);

/// Rotation of a quaternion [w, x, y, z] as pyquaternion computes it (normalised unless
/// |1 - |q|^2| < 1e-14; R = (Q(q) * conj(Qbar(q))^T)[1:, 1:]).
Eigen::Matrix3d pyquaternion_rotation(const Eigen::Vector4d& q_wxyz);

/// Ray origins of one sample from poses, SparseOcc's EgoPoseDataset algorithm (section 2.1).
///   T_global_from_sensor[j]: pose of the LiDAR of frame j of the clip (all frames, in order).
///   T_ego_from_sensor_i:     the LiDAR's extrinsic at the current frame i.
/// Each frame's LiDAR position in sensor frame i is rounded to float32, mapped into ego frame i,
/// kept when |x| < limit_m and |y| < limit_m (strict; z not tested); more than max_origins
/// candidates are subsampled at round(linspace(0, n-1, max_origins)). Result: ego frame, metres.
std::vector<Eigen::Vector3d> ego_pose_origins(const std::vector<Eigen::Matrix4d>& T_global_from_sensor, size_t i,
                                              const Eigen::Matrix4d& T_ego_from_sensor_i, double limit_m = 39.0,
                                              size_t max_origins = 8);

/// 4x4 from translation and pyquaternion rotation (nuScenes calibration records).
Eigen::Matrix4d pose_matrix(const Eigen::Vector3d& t_m, const Eigen::Vector4d& q_wxyz);

}  // namespace hocc::metrics
