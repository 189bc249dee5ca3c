// Internals shared by the ray caster's translation units (not a public API):
//   ray_cast.cpp       public entry points, the reference port, the scalar fast path, dispatch
//   ray_cast_simd.cpp  the AVX2 and AVX-512 kernels
//
// Everything defined here has the default target: the SIMD file compiles its kernels with
// per-function __attribute__((target(...))), never with -mavx2 / -mavx512f for the whole file,
// so that no inline or template function from here is emitted with AVX code as a COMDAT symbol
// the linker could pick for every caller (SIGILL on CPUs without the extension).
//
// Units: "voxel units" are distances and coordinates divided by the voxel size, measured from the
// grid's min corner (voxel (i, j, k) spans [i, i+1) x [j, j+1) x [k, k+1)).
#pragma once

#include <Eigen/Core>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "metrics/ray_cast.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HOCC_RAY_AVX2 1  // the SIMD kernels of ray_cast_simd.cpp exist (chosen at run time)
#else
#define HOCC_RAY_AVX2 0
#endif

namespace hocc::metrics::detail {

// The grid as the reference sees it: it feeds the corner and voxel size through float32 tensors.
struct GridF {
  double min[3];  // ego frame, m: double(float32(min_m))
  double voxel;   // m: double(float32(voxel))
  float voxel_f;  // m: float32(voxel)
  int dims[3];    // X, Y, Z
};

// Why: nvcc contracts a*b + c into fma by default; the reference rows were matched with this.
__attribute__((always_inline)) inline double length3(double rx, double ry, double rz, bool fma) {
  // __builtin_fma is one instruction where the caller is compiled for FMA (setup_from_fma), the
  // correctly rounded libm fma elsewhere: the same value either way.
  if (fma) return std::sqrt(__builtin_fma(rz, rz, __builtin_fma(ry, ry, rx * rx)));
  volatile double a = rx * rx;  // volatile keeps the compiler from contracting on FMA targets
  volatile double b = ry * ry;
  volatile double c = rz * rz;
  return std::sqrt((a + b) + c);
}

// The kernel's set-up of one ray: origin o (ego frame, m), float32 unit direction dir (ego frame).
// No a * b + c appears below (only the explicit fma), so FP contraction cannot change a value.
__attribute__((always_inline)) inline RaySetup setup_from_impl(const GridF& g, const Eigen::Vector3d& o,
                                                               const Eigen::Vector3f& dir, const RayCastOptions& opt) {
  float ov[3], ev[3];
  if (opt.origin_precision == OriginPrecision::kFloat64) {
    for (int a = 0; a < 3; ++a) {
      ov[a] = static_cast<float>((o[a] - g.min[a]) / g.voxel);
      ev[a] = static_cast<float>(((static_cast<double>(dir[a]) + o[a]) - g.min[a]) / g.voxel);
    }
  } else {
    for (int a = 0; a < 3; ++a) {
      const float of = static_cast<float>(o[a]);
      const float mf = static_cast<float>(g.min[a]);
      ov[a] = (of - mf) / g.voxel_f;
      ev[a] = ((dir[a] + of) - mf) / g.voxel_f;
    }
  }
  RaySetup s;
  double r[3];
  for (int a = 0; a < 3; ++a) {
    s.o[a] = ov[a];
    r[a] = static_cast<double>(ev[a]) - static_cast<double>(ov[a]);
  }
  const double len = length3(r[0], r[1], r[2], opt.fma_length);
  for (int a = 0; a < 3; ++a) {
    s.d[a] = r[a] / len;
    s.v[a] = static_cast<int>(s.o[a]);
    s.step[a] = s.d[a] >= 0 ? 1 : -1;
    const double next = s.v[a] + (s.step[a] < 0 ? 0 : 1);
    s.t_max[a] = s.d[a] != 0 ? (next - s.o[a]) / s.d[a] : DBL_MAX;
    s.t_delta[a] = s.d[a] != 0 ? s.step[a] / s.d[a] : DBL_MAX;
  }
  return s;
}

/// setup_from_impl compiled for the default target (ray_cast.cpp).
RaySetup setup_from(const GridF& g, const Eigen::Vector3d& o, const Eigen::Vector3f& dir, const RayCastOptions& opt);

/// Depth in metres from an exit distance in voxel units, rounded as the reference does.
inline float depth_m(double depth_vox, float voxel_f) { return static_cast<float>(depth_vox) * voxel_f; }

/// Everything a range of rays needs: inputs, the packed occupancy and the output rows. Ray k is
/// direction k % nr from origin k / nr (origin-major rows, as the public API returns them).
struct CastCtx {
  const GridF* g;
  const uint8_t* occ2;                          // X*Y*Z x-major; bit 0: grid a occupied, bit 1: grid b occupied
  const uint8_t* occ_padded;                    // the same with a one-voxel border (SIMD kernels; see pad_occupancy)
  uint8_t planes;                               // 1: grid a only, 3: grids a and b
  const std::vector<Eigen::Vector3d>* origins;  // ego frame, m
  const RayPattern* pattern;
  const RayCastOptions* opt;
  const uint8_t* sem_a;  // semantics of grid a (labels of the rows), X*Y*Z x-major
  const uint8_t* sem_b;  // grid b, or nullptr
  RayHit* out_a;
  RayHit* out_b;  // nullptr when planes == 1
  size_t nr;      // directions per origin
};

/// Writes row k of each grid: hit voxel hv[p] (x-major index), exit distance hd[p] (voxel units;
/// -1 when not entered) and whether the ray entered the grid.
inline void write_rows(const CastCtx& c, size_t k, const uint32_t hv[2], const double hd[2], bool entered) {
  RayHit& ha = c.out_a[k];
  ha.voxel = hv[0];
  ha.depth_m = depth_m(hd[0], c.g->voxel_f);
  ha.label = c.sem_a[hv[0]];
  ha.entered = entered;
  if (c.out_b) {
    RayHit& hb = c.out_b[k];
    hb.voxel = hv[1];
    hb.depth_m = depth_m(hd[1], c.g->voxel_f);
    hb.label = c.sem_b[hv[1]];
    hb.entered = entered;
  }
}

inline RaySetup setup_of(const CastCtx& c, size_t k) {
  return setup_from(*c.g, (*c.origins)[k / c.nr], c.pattern->dirs[k % c.nr], *c.opt);
}

/// Scalar fast traversal of ray k from its set-up s; writes its rows (ray_cast.cpp).
void cast_one_scalar(const CastCtx& c, size_t k, const RaySetup& s);

#if HOCC_RAY_AVX2
// ray_cast_simd.cpp. The kernels need X+Y+Z <= max_step and c.occ_padded; they cast rays [b, e).
bool cpu_has_avx2();    // AVX2 and FMA
bool cpu_has_avx512();  // AVX-512F
/// The padded occupancy the kernels gather from, built from occ2 (layout as CastCtx::occ2; the
/// padding's layout is in the .cpp).
std::vector<uint8_t> pad_occupancy(const GridF& g, const uint8_t* occ2);
// Declared with the definitions' target attributes: the caller must have checked cpu_has_*.
__attribute__((target("avx2"))) void cast_range_avx2(const CastCtx& c, size_t b, size_t e);
__attribute__((target("avx512f,avx2,fma"))) void cast_range_avx512(const CastCtx& c, size_t b, size_t e);
#endif

}  // namespace hocc::metrics::detail
