#include "metrics/ray_cast.h"

#include <Eigen/LU>
#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "core/parallel.h"
#include "core/transform.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define HOCC_RAY_AVX2 1
#else
#define HOCC_RAY_AVX2 0
#endif

namespace hocc::metrics {

namespace {


// The reference feeds the grid corner and voxel size through float32 tensors.
struct GridF {
  double min[3];
  double voxel;       // double(float32(voxel))
  float voxel_f;
  int dims[3];
};

// double(float32(x)). Why volatile: GCC 12.2 at -O2 vectorises grid_f's x and y conversions as a
// pair and, in some inlined copies (setup_ray, cast_rays_reference) but not in others
// (cast_impl), folds the double -> float -> double round trip away: for a min_m that is not a
// float32 value the reference port and the fast path took different grid corners.
inline double float32_of(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

GridF grid_f(const GridSpec& g) {
  GridF r;
  for (int a = 0; a < 3; ++a) {
    r.min[a] = float32_of(g.min_m[a]);
    r.dims[a] = g.dims[a];
  }
  r.voxel_f = static_cast<float>(g.voxel_m);
  r.voxel = static_cast<double>(r.voxel_f);
  return r;
}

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

RaySetup setup_from(const GridF& g, const Eigen::Vector3d& o, const Eigen::Vector3f& dir, const RayCastOptions& opt) {
  return setup_from_impl(g, o, dir, opt);
}

inline float depth_m(double depth_vox, float voxel_f) {
  return static_cast<float>(depth_vox) * voxel_f;
}

// Occupancy as the kernel sees it: sigma = 1 below free, 0 at free, float(sem) above free; a
// voxel counts as occupied when sigma > 0.5, i.e. exactly when sem != free.
inline bool occupied(uint8_t s, uint8_t free_id) { return s != free_id; }

void check_inputs(const GridSpec& grid, const std::vector<Eigen::Vector3d>& origins, const RayPattern& p) {
  if (grid.dims.minCoeff() <= 0) throw std::invalid_argument("ray casting: empty grid");
  if (grid.num_voxels() >= (size_t(1) << 32)) throw std::invalid_argument("ray casting: grid too large");
  (void)origins;
  (void)p;
}

// Fast traversal of one ray for up to two occupancy bit planes (bit 0 and bit 1 of occ2).
// Stops as soon as every requested plane has its first occupied voxel.
inline void traverse(const RaySetup& s, const GridF& g, const uint8_t* occ2, uint8_t planes, int max_step,
                     uint32_t hit_voxel[2], double hit_dist[2], bool& entered) {
  int v[3] = {s.v[0], s.v[1], s.v[2]};
  double tm[3] = {s.t_max[0], s.t_max[1], s.t_max[2]};
  const double td[3] = {s.t_delta[0], s.t_delta[1], s.t_delta[2]};
  const int st[3] = {s.step[0], s.step[1], s.step[2]};
  const unsigned X = g.dims[0], Y = g.dims[1], Z = g.dims[2];
  const long stride[3] = {long(Y) * Z, long(Z), 1};
  const long sstride[3] = {stride[0] * st[0], stride[1] * st[1], stride[2] * st[2]};
  long idx = (long(v[0]) * Y + v[1]) * Z + v[2];
  bool was_inside = false;
  uint8_t need = planes;
  uint32_t last_voxel = 0;
  double last_dist = 0;
  int steps = 0;
  // Branch-free axis choice (same strict '<' rules as the kernel): the choice is data dependent
  // and unpredictable, so selects beat branches; adding 0.0 to the other tMax values is exact.
  double tx = tm[0], ty = tm[1], tz = tm[2];
  int vx = v[0], vy = v[1], vz = v[2];
  while (true) {
    const bool inside = unsigned(vx) < X && unsigned(vy) < Y && unsigned(vz) < Z;
    if (!inside && was_inside) break;
    const bool cx = (tx < ty) & (tx < tz);
    const bool cy = !(tx < ty) & (ty < tz);
    const bool cz = !cx & !cy;
    const double dist = cx ? tx : (cy ? ty : tz);
    if (inside) {
      was_inside = true;
      const uint8_t o = occ2[idx] & need;
      last_voxel = static_cast<uint32_t>(idx);
      last_dist = dist;
      if (o) {
        if (o & 1) { hit_voxel[0] = last_voxel; hit_dist[0] = dist; }
        if (o & 2) { hit_voxel[1] = last_voxel; hit_dist[1] = dist; }
        need &= static_cast<uint8_t>(~o);
        if (!need) break;
      }
    }
    tx = cx ? tx + td[0] : tx;
    ty = cy ? ty + td[1] : ty;
    tz = cz ? tz + td[2] : tz;
    vx += cx ? st[0] : 0;
    vy += cy ? st[1] : 0;
    vz += cz ? st[2] : 0;
    idx += cx ? sstride[0] : (cy ? sstride[1] : sstride[2]);
    if (++steps > max_step) break;
  }
  entered = was_inside;
  for (int p = 0; p < 2; ++p) {
    if (need & (1u << p)) {
      if (was_inside) { hit_voxel[p] = last_voxel; hit_dist[p] = last_dist; }
      else { hit_voxel[p] = 0; hit_dist[p] = -1.0; }
    }
  }
}

// Everything a range of rays needs: inputs, the packed occupancy and the output rows.
struct CastCtx {
  const GridF* g;
  const uint8_t* occ2;  // bit 0: grid a occupied, bit 1: grid b occupied (scalar traversal)
  const uint8_t* occ_padded;  // the same with a one-voxel kOutside border (AVX2 kernel)
  uint8_t planes;
  const std::vector<Eigen::Vector3d>* origins;
  const RayPattern* pattern;
  const RayCastOptions* opt;
  const uint8_t* sem_a;
  const uint8_t* sem_b;
  RayHit* out_a;
  RayHit* out_b;
  size_t nr;
};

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

inline void cast_one_scalar(const CastCtx& c, size_t k, const RaySetup& s) {
  uint32_t hv[2];
  double hd[2];
  bool entered;
  traverse(s, *c.g, c.occ2, c.planes, c.opt->max_step, hv, hd, entered);
  write_rows(c, k, hv, hd, entered);
}

void cast_range_scalar(const CastCtx& c, size_t b, size_t e) {
  for (size_t k = b; k < e; ++k) cast_one_scalar(c, k, setup_of(c, k));
}

#if HOCC_RAY_AVX2
__attribute__((target("avx2,fma"))) RaySetup setup_from_fma(const GridF& g, const Eigen::Vector3d& o,
                                                            const Eigen::Vector3f& dir, const RayCastOptions& opt) {
  return setup_from_impl(g, o, dir, opt);
}

// Set-up of a batch of rays, SoA, for the AVX2 kernel.
constexpr int kBatch = 64;
struct alignas(32) SetupBatch {
  double t_max[3][kBatch], t_delta[3][kBatch];
  int32_t v[3][kBatch], step[3][kBatch];
};

inline void store_setup(SetupBatch& B, int j, const RaySetup& s) {
  for (int a = 0; a < 3; ++a) {
    B.t_max[a][j] = s.t_max[a];
    B.t_delta[a][j] = s.t_delta[a];
    B.v[a][j] = s.v[a];
    B.step[a][j] = s.step[a];
  }
}

// Rays k0 .. k0+n-1, four at a time with the scalar set-up's operations lane by lane (float32
// rounding by cvtpd_ps, correctly rounded div/sqrt/fma, the same selects). Only for the default
// options (float64 origins, FMA length); otherwise the scalar set-up fills the batch. No
// multiply-add appears except the explicit fma, so FP contraction cannot change a value.
__attribute__((target("avx2,fma"))) void setup_batch(const CastCtx& c, size_t k0, int n, SetupBatch& B) {
  const RayCastOptions& opt = *c.opt;
  if (opt.origin_precision != OriginPrecision::kFloat64 || !opt.fma_length) {
    for (int j = 0; j < n; ++j) store_setup(B, j, setup_from_fma(*c.g, (*c.origins)[(k0 + j) / c.nr],
                                                               c.pattern->dirs[(k0 + j) % c.nr], opt));
    return;
  }
  const GridF& g = *c.g;
  const __m256d voxel = _mm256_set1_pd(g.voxel);
  const __m256d one = _mm256_set1_pd(1.0), dmax = _mm256_set1_pd(DBL_MAX), zero = _mm256_setzero_pd();
  // origin / direction of every ray of the batch without a division per ray
  const Eigen::Vector3d* ob[kBatch];
  const Eigen::Vector3f* db[kBatch];
  size_t t = k0 / c.nr, r = k0 % c.nr;
  for (int j = 0; j < n; ++j) {
    ob[j] = &(*c.origins)[t];
    db[j] = &c.pattern->dirs[r];
    if (++r == c.nr) r = 0, ++t;
  }
  for (int j = 0; j < n; j += 4) {
    const Eigen::Vector3d* o[4];
    const Eigen::Vector3f* dr[4];
    for (int l = 0; l < 4; ++l) {
      const int jj = std::min(j + l, n - 1);
      o[l] = ob[jj];
      dr[l] = db[jj];
    }
    __m256d ov[3], r[3];
    for (int a = 0; a < 3; ++a) {
      const __m256d oa = _mm256_setr_pd((*o[0])[a], (*o[1])[a], (*o[2])[a], (*o[3])[a]);
      const __m256d da = _mm256_setr_pd((*dr[0])[a], (*dr[1])[a], (*dr[2])[a], (*dr[3])[a]);
      const __m256d mn = _mm256_set1_pd(g.min[a]);
      ov[a] = _mm256_cvtps_pd(_mm256_cvtpd_ps(_mm256_div_pd(_mm256_sub_pd(oa, mn), voxel)));
      const __m256d ev = _mm256_cvtps_pd(_mm256_cvtpd_ps(_mm256_div_pd(_mm256_sub_pd(_mm256_add_pd(da, oa), mn), voxel)));
      r[a] = _mm256_sub_pd(ev, ov[a]);
    }
    const __m256d len =
        _mm256_sqrt_pd(_mm256_fmadd_pd(r[2], r[2], _mm256_fmadd_pd(r[1], r[1], _mm256_mul_pd(r[0], r[0]))));
    const int m = std::min(4, n - j);
    for (int a = 0; a < 3; ++a) {
      const __m256d d = _mm256_div_pd(r[a], len);
      const __m128i v = _mm256_cvttpd_epi32(ov[a]);
      const __m256d ge = _mm256_cmp_pd(d, zero, _CMP_GE_OQ);         // step = d >= 0 ? 1 : -1
      const __m256d stepd = _mm256_blendv_pd(_mm256_set1_pd(-1.0), one, ge);
      const __m256d next = _mm256_add_pd(_mm256_cvtepi32_pd(v), _mm256_and_pd(ge, one));
      const __m256d nz = _mm256_cmp_pd(d, zero, _CMP_NEQ_UQ);        // d != 0
      const __m256d tm = _mm256_blendv_pd(dmax, _mm256_div_pd(_mm256_sub_pd(next, ov[a]), d), nz);
      const __m256d td = _mm256_blendv_pd(dmax, _mm256_div_pd(stepd, d), nz);
      alignas(32) double tmv[4], tdv[4], sv[4];
      alignas(16) int32_t vv[4];
      _mm256_store_pd(tmv, tm);
      _mm256_store_pd(tdv, td);
      _mm256_store_pd(sv, stepd);
      _mm_store_si128(reinterpret_cast<__m128i*>(vv), v);
      for (int l = 0; l < m; ++l) {
        B.t_max[a][j + l] = tmv[l];
        B.t_delta[a][j + l] = tdv[l];
        B.v[a][j + l] = vv[l];
        B.step[a][j + l] = static_cast<int32_t>(sv[l]);
      }
    }
  }
}

// Four rays per AVX2 vector (one double lane each), two vectors in flight so that their
// dependency chains (compare -> select -> add of tMax) overlap. Every lane performs exactly the
// scalar kernel's operations on its own ray: the same strict '<' compares, the same tMax +=
// tDelta additions in the same order (the sum is computed and then selected, never "+ 0.0"), so
// the rows are bit-identical. Occupancy is gathered from a byte grid padded by one voxel on every
// side: bits 0/1 = voxel occupied in grid a/b, bit 2 = outside (the padding), so one gather tests
// both grids and the exit; the gather is off the tMax chain. A lane whose voxel is occupied in a
// needed grid or lies outside drops to the scalar bookkeeping, which records hits, writes the
// rows of finished rays and refills the lane with the next ray.
//
// Only rays whose origin voxel is inside the grid take this path (they are inside from the first
// step and finish when they first step out, at most X+Y+Z-2 steps later, so MAX_STEP cannot
// trigger when X+Y+Z <= max_step); all other rays run the scalar traversal.
constexpr int kLanes = 4;
constexpr int kGroups = 2;
constexpr int kSlots = kLanes * kGroups;
constexpr int32_t kOutside = 4;

template <int kSlots>
struct alignas(64) LaneStateT {
  double tx[kSlots], ty[kSlots], tz[kSlots];
  double dx[kSlots], dy[kSlots], dz[kSlots];
  int64_t idx[kSlots], sx[kSlots], sy[kSlots], sz[kSlots];  // padded index, signed strides
  int64_t pidx[kSlots];   // previous voxel (padded index) and the distance at which it was left
  double pdist[kSlots];
  double dist[kSlots];    // exit distance of voxel idx (slow path only)
  int64_t nidx[kSlots];   // state after the step (slow path only)
  double ntx[kSlots], nty[kSlots], ntz[kSlots];
  int32_t need[kSlots];   // planes still without a hit | kOutside; 0 = parked slot
  int32_t occ[kSlots];
  size_t ray[kSlots];
  uint32_t hv[kSlots][2];
  double hd[kSlots][2];
  bool active[kSlots];
};
using LaneState = LaneStateT<kSlots>;

struct Group {
  __m256d tx, ty, tz, pdist;
  __m256i idx, pidx;
  __m128i need;
};

__attribute__((target("avx2"), always_inline)) inline Group load_group(const LaneState& L, int gi) {
  const int o = gi * kLanes;
  Group G;
  G.tx = _mm256_load_pd(L.tx + o);
  G.ty = _mm256_load_pd(L.ty + o);
  G.tz = _mm256_load_pd(L.tz + o);
  G.pdist = _mm256_load_pd(L.pdist + o);
  G.idx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.idx + o));
  G.pidx = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.pidx + o));
  G.need = _mm_load_si128(reinterpret_cast<const __m128i*>(L.need + o));
  return G;
}

// One traversal step of the four lanes of group gi. Returns true (after spilling the group) when
// some lane's voxel is occupied in a needed grid or outside the grid.
__attribute__((target("avx2"), always_inline)) inline bool step_group(Group& G, LaneState& L, int gi,
                                                                       const uint8_t* occ) {
  const int o = gi * kLanes;
  const __m128i oc = _mm_and_si128(_mm256_i64gather_epi32(reinterpret_cast<const int*>(occ), G.idx, 1), G.need);
  const __m256d xy = _mm256_cmp_pd(G.tx, G.ty, _CMP_LT_OQ);
  const __m256d xz = _mm256_cmp_pd(G.tx, G.tz, _CMP_LT_OQ);
  const __m256d yz = _mm256_cmp_pd(G.ty, G.tz, _CMP_LT_OQ);
  const __m256d cx = _mm256_and_pd(xy, xz);
  const __m256d cy = _mm256_andnot_pd(xy, yz);
  const __m256d cxy = _mm256_or_pd(cx, cy);  // z steps where neither x nor y does
  const __m256d dist = _mm256_blendv_pd(_mm256_blendv_pd(G.tz, G.ty, cy), G.tx, cx);
  const __m256d ntx = _mm256_blendv_pd(G.tx, _mm256_add_pd(G.tx, _mm256_load_pd(L.dx + o)), cx);
  const __m256d nty = _mm256_blendv_pd(G.ty, _mm256_add_pd(G.ty, _mm256_load_pd(L.dy + o)), cy);
  const __m256d ntz = _mm256_blendv_pd(_mm256_add_pd(G.tz, _mm256_load_pd(L.dz + o)), G.tz, cxy);
  const __m256d sx = _mm256_load_pd(reinterpret_cast<const double*>(L.sx + o));
  const __m256d sy = _mm256_load_pd(reinterpret_cast<const double*>(L.sy + o));
  const __m256d sz = _mm256_load_pd(reinterpret_cast<const double*>(L.sz + o));
  const __m256i sel = _mm256_castpd_si256(_mm256_blendv_pd(_mm256_blendv_pd(sz, sy, cy), sx, cx));
  const __m256i nidx = _mm256_add_epi64(G.idx, sel);
  if (!_mm_testz_si128(oc, oc)) {
    _mm256_store_si256(reinterpret_cast<__m256i*>(L.idx + o), G.idx);
    _mm256_store_si256(reinterpret_cast<__m256i*>(L.pidx + o), G.pidx);
    _mm256_store_pd(L.pdist + o, G.pdist);
    _mm256_store_pd(L.dist + o, dist);
    _mm256_store_si256(reinterpret_cast<__m256i*>(L.nidx + o), nidx);
    _mm256_store_pd(L.ntx + o, ntx);
    _mm256_store_pd(L.nty + o, nty);
    _mm256_store_pd(L.ntz + o, ntz);
    _mm_store_si128(reinterpret_cast<__m128i*>(L.occ + o), oc);
    return true;
  }
  G.pidx = G.idx;
  G.pdist = dist;
  G.tx = ntx;
  G.ty = nty;
  G.tz = ntz;
  G.idx = nidx;
  return false;
}

__attribute__((target("avx2"))) void cast_range_avx2(const CastCtx& c, size_t b, size_t e) {
  LaneState L;
  const int X = c.g->dims[0], Y = c.g->dims[1], Z = c.g->dims[2];
  const int64_t PY = Y + 2, PZ = Z + 2;
  const int64_t stride[3] = {PY * PZ, PZ, 1};
  const int dims[3] = {X, Y, Z};
  (void)dims;
  size_t next = b;
  int nactive = 0;
  const uint32_t PYZ32 = static_cast<uint32_t>(PY * PZ), PZ32 = static_cast<uint32_t>(PZ);
  const auto unpad = [&](int64_t p) {  // padded index -> x-major index of the grid (32-bit divisions)
    const uint32_t q = static_cast<uint32_t>(p);
    const uint32_t x = q / PYZ32 - 1, rem = q % PYZ32;
    const uint32_t y = rem / PZ32 - 1, z = rem % PZ32 - 1;
    return (x * uint32_t(Y) + y) * uint32_t(Z) + z;
  };
  // Loads the next ray that starts inside the grid into slot l (others are cast scalar here);
  // parks the slot (need = 0: never leaves the fast loop, never moves) when the range is done.
  SetupBatch B;
  int bpos = 0, bn = 0;
  auto refill = [&](int l) {
    while (next < e) {
      if (bpos == bn) {
        bn = static_cast<int>(std::min<size_t>(kBatch, e - next));
        setup_batch(c, next, bn, B);
        bpos = 0;
      }
      const size_t k = next++;
      const int j = bpos++;
      if (!(unsigned(B.v[0][j]) < unsigned(X) && unsigned(B.v[1][j]) < unsigned(Y) && unsigned(B.v[2][j]) < unsigned(Z))) {
        cast_one_scalar(c, k, setup_of(c, k));
        continue;
      }
      RaySetup s;
      for (int a = 0; a < 3; ++a) {
        s.t_max[a] = B.t_max[a][j];
        s.t_delta[a] = B.t_delta[a][j];
        s.v[a] = B.v[a][j];
        s.step[a] = B.step[a][j];
      }
      L.tx[l] = s.t_max[0]; L.ty[l] = s.t_max[1]; L.tz[l] = s.t_max[2];
      L.dx[l] = s.t_delta[0]; L.dy[l] = s.t_delta[1]; L.dz[l] = s.t_delta[2];
      L.idx[l] = ((s.v[0] + 1) * PY + (s.v[1] + 1)) * PZ + (s.v[2] + 1);
      L.sx[l] = stride[0] * s.step[0];
      L.sy[l] = stride[1] * s.step[1];
      L.sz[l] = stride[2] * s.step[2];
      L.pidx[l] = L.idx[l];
      L.pdist[l] = 0;
      L.need[l] = c.planes | kOutside;
      L.ray[l] = k;
      L.active[l] = true;
      return;
    }
    L.tx[l] = L.ty[l] = L.tz[l] = 0;
    L.dx[l] = L.dy[l] = L.dz[l] = 0;
    L.idx[l] = L.sx[l] = L.sy[l] = L.sz[l] = L.pidx[l] = 0;
    L.pdist[l] = 0;
    L.need[l] = 0;
    L.active[l] = false;
  };
  for (int l = 0; l < kSlots; ++l) {
    refill(l);
    nactive += L.active[l];
  }
  auto finish = [&](int l) {
    if (c.planes == 1) L.hv[l][1] = 0, L.hd[l][1] = -1.0;
    write_rows(c, L.ray[l], L.hv[l], L.hd[l], true);
    refill(l);
    if (!L.active[l]) --nactive;
  };
  // Scalar bookkeeping of the lanes of group gi after a slow step.
  auto handle = [&](int gi) {
    for (int l = gi * kLanes; l < (gi + 1) * kLanes; ++l) {
      const int32_t o = L.occ[l];
      if (o & kOutside) {  // left the grid: planes without a hit end at the last voxel of the path
        for (int p = 0; p < 2; ++p)
          if (L.need[l] & (1 << p)) {
            L.hv[l][p] = unpad(L.pidx[l]);
            L.hd[l][p] = L.pdist[l];
          }
        finish(l);
        continue;
      }
      if (o) {
        for (int p = 0; p < 2; ++p)
          if (o & (1 << p)) {
            L.hv[l][p] = unpad(L.idx[l]);
            L.hd[l][p] = L.dist[l];
          }
        L.need[l] &= ~o;
        if (!(L.need[l] & 3)) { finish(l); continue; }
      }
      // the lane goes on: commit its step
      L.pidx[l] = L.idx[l];
      L.pdist[l] = L.dist[l];
      L.idx[l] = L.nidx[l];
      L.tx[l] = L.ntx[l];
      L.ty[l] = L.nty[l];
      L.tz[l] = L.ntz[l];
    }
  };
  Group g0 = load_group(L, 0), g1 = load_group(L, 1);
  while (nactive > 0) {
    const bool s0 = step_group(g0, L, 0, c.occ_padded);
    const bool s1 = step_group(g1, L, 1, c.occ_padded);
    if (s0) { handle(0); g0 = load_group(L, 0); }
    if (s1) { handle(1); g1 = load_group(L, 1); }
  }
}

// AVX-512 variant of the same kernel: 8 rays per vector, mask registers instead of blends; the
// masked adds leave the other lanes' tMax untouched (no "+ 0.0"), so the values are the same.
constexpr int kLanes512 = 8;
constexpr int kSlots512 = kLanes512 * kGroups;

struct Group512 {
  __m512d tx, ty, tz, pdist;
  __m512i idx, pidx;
  __m256i need;
};

__attribute__((target("avx512f,avx2,fma"), always_inline)) inline Group512 load_group512(const LaneStateT<kSlots512>& L,
                                                                                         int gi) {
  const int o = gi * kLanes512;
  Group512 G;
  G.tx = _mm512_load_pd(L.tx + o);
  G.ty = _mm512_load_pd(L.ty + o);
  G.tz = _mm512_load_pd(L.tz + o);
  G.pdist = _mm512_load_pd(L.pdist + o);
  G.idx = _mm512_load_si512(L.idx + o);
  G.pidx = _mm512_load_si512(L.pidx + o);
  G.need = _mm256_load_si256(reinterpret_cast<const __m256i*>(L.need + o));
  return G;
}

__attribute__((target("avx512f,avx2,fma"), always_inline)) inline bool step_group512(Group512& G, LaneStateT<kSlots512>& L,
                                                                                     int gi, const uint8_t* occ) {
  const int o = gi * kLanes512;
  // The masked form with an explicit zero source: the unmasked one starts from an undefined
  // register, which GCC 12 reports as maybe-uninitialized once this is inlined.
  const __m256i oc =
      _mm256_and_si256(_mm512_mask_i64gather_epi32(_mm256_setzero_si256(), __mmask8(0xFF), G.idx, occ, 1), G.need);
  const __mmask8 xy = _mm512_cmp_pd_mask(G.tx, G.ty, _CMP_LT_OQ);
  const __mmask8 xz = _mm512_cmp_pd_mask(G.tx, G.tz, _CMP_LT_OQ);
  const __mmask8 yz = _mm512_cmp_pd_mask(G.ty, G.tz, _CMP_LT_OQ);
  const __mmask8 cx = xy & xz;
  const __mmask8 cy = static_cast<__mmask8>(~xy & yz);
  const __mmask8 cz = static_cast<__mmask8>(~(cx | cy));
  const __m512d dist = _mm512_mask_blend_pd(cx, _mm512_mask_blend_pd(cy, G.tz, G.ty), G.tx);
  const __m512d ntx = _mm512_mask_add_pd(G.tx, cx, G.tx, _mm512_load_pd(L.dx + o));
  const __m512d nty = _mm512_mask_add_pd(G.ty, cy, G.ty, _mm512_load_pd(L.dy + o));
  const __m512d ntz = _mm512_mask_add_pd(G.tz, cz, G.tz, _mm512_load_pd(L.dz + o));
  const __m512i sel = _mm512_mask_blend_epi64(cx, _mm512_mask_blend_epi64(cy, _mm512_load_si512(L.sz + o),
                                                                          _mm512_load_si512(L.sy + o)),
                                              _mm512_load_si512(L.sx + o));
  const __m512i nidx = _mm512_add_epi64(G.idx, sel);
  if (!_mm256_testz_si256(oc, oc)) {
    _mm512_store_si512(L.idx + o, G.idx);
    _mm512_store_si512(L.pidx + o, G.pidx);
    _mm512_store_pd(L.pdist + o, G.pdist);
    _mm512_store_pd(L.dist + o, dist);
    _mm512_store_si512(L.nidx + o, nidx);
    _mm512_store_pd(L.ntx + o, ntx);
    _mm512_store_pd(L.nty + o, nty);
    _mm512_store_pd(L.ntz + o, ntz);
    _mm256_store_si256(reinterpret_cast<__m256i*>(L.occ + o), oc);
    return true;
  }
  G.pidx = G.idx;
  G.pdist = dist;
  G.tx = ntx;
  G.ty = nty;
  G.tz = ntz;
  G.idx = nidx;
  return false;
}

__attribute__((target("avx512f,avx2,fma"))) void cast_range_avx512(const CastCtx& c, size_t b, size_t e) {
  LaneStateT<kSlots512> L;
  const int X = c.g->dims[0], Y = c.g->dims[1], Z = c.g->dims[2];
  const int64_t PY = Y + 2, PZ = Z + 2;
  const int64_t stride[3] = {PY * PZ, PZ, 1};
  const int dims[3] = {X, Y, Z};
  (void)dims;
  size_t next = b;
  int nactive = 0;
  const uint32_t PYZ32 = static_cast<uint32_t>(PY * PZ), PZ32 = static_cast<uint32_t>(PZ);
  const auto unpad = [&](int64_t p) {  // padded index -> x-major index of the grid (32-bit divisions)
    const uint32_t q = static_cast<uint32_t>(p);
    const uint32_t x = q / PYZ32 - 1, rem = q % PYZ32;
    const uint32_t y = rem / PZ32 - 1, z = rem % PZ32 - 1;
    return (x * uint32_t(Y) + y) * uint32_t(Z) + z;
  };
  // Loads the next ray that starts inside the grid into slot l (others are cast scalar here);
  // parks the slot (need = 0: never leaves the fast loop, never moves) when the range is done.
  SetupBatch B;
  int bpos = 0, bn = 0;
  auto refill = [&](int l) {
    while (next < e) {
      if (bpos == bn) {
        bn = static_cast<int>(std::min<size_t>(kBatch, e - next));
        setup_batch(c, next, bn, B);
        bpos = 0;
      }
      const size_t k = next++;
      const int j = bpos++;
      if (!(unsigned(B.v[0][j]) < unsigned(X) && unsigned(B.v[1][j]) < unsigned(Y) && unsigned(B.v[2][j]) < unsigned(Z))) {
        cast_one_scalar(c, k, setup_of(c, k));
        continue;
      }
      RaySetup s;
      for (int a = 0; a < 3; ++a) {
        s.t_max[a] = B.t_max[a][j];
        s.t_delta[a] = B.t_delta[a][j];
        s.v[a] = B.v[a][j];
        s.step[a] = B.step[a][j];
      }
      L.tx[l] = s.t_max[0]; L.ty[l] = s.t_max[1]; L.tz[l] = s.t_max[2];
      L.dx[l] = s.t_delta[0]; L.dy[l] = s.t_delta[1]; L.dz[l] = s.t_delta[2];
      L.idx[l] = ((s.v[0] + 1) * PY + (s.v[1] + 1)) * PZ + (s.v[2] + 1);
      L.sx[l] = stride[0] * s.step[0];
      L.sy[l] = stride[1] * s.step[1];
      L.sz[l] = stride[2] * s.step[2];
      L.pidx[l] = L.idx[l];
      L.pdist[l] = 0;
      L.need[l] = c.planes | kOutside;
      L.ray[l] = k;
      L.active[l] = true;
      return;
    }
    L.tx[l] = L.ty[l] = L.tz[l] = 0;
    L.dx[l] = L.dy[l] = L.dz[l] = 0;
    L.idx[l] = L.sx[l] = L.sy[l] = L.sz[l] = L.pidx[l] = 0;
    L.pdist[l] = 0;
    L.need[l] = 0;
    L.active[l] = false;
  };
  for (int l = 0; l < kSlots512; ++l) {
    refill(l);
    nactive += L.active[l];
  }
  auto finish = [&](int l) {
    if (c.planes == 1) L.hv[l][1] = 0, L.hd[l][1] = -1.0;
    write_rows(c, L.ray[l], L.hv[l], L.hd[l], true);
    refill(l);
    if (!L.active[l]) --nactive;
  };
  // Scalar bookkeeping of the lanes of group gi after a slow step.
  auto handle = [&](int gi) {
    for (int l = gi * kLanes512; l < (gi + 1) * kLanes512; ++l) {
      const int32_t o = L.occ[l];
      if (o & kOutside) {  // left the grid: planes without a hit end at the last voxel of the path
        for (int p = 0; p < 2; ++p)
          if (L.need[l] & (1 << p)) {
            L.hv[l][p] = unpad(L.pidx[l]);
            L.hd[l][p] = L.pdist[l];
          }
        finish(l);
        continue;
      }
      if (o) {
        for (int p = 0; p < 2; ++p)
          if (o & (1 << p)) {
            L.hv[l][p] = unpad(L.idx[l]);
            L.hd[l][p] = L.dist[l];
          }
        L.need[l] &= ~o;
        if (!(L.need[l] & 3)) { finish(l); continue; }
      }
      // the lane goes on: commit its step
      L.pidx[l] = L.idx[l];
      L.pdist[l] = L.dist[l];
      L.idx[l] = L.nidx[l];
      L.tx[l] = L.ntx[l];
      L.ty[l] = L.nty[l];
      L.tz[l] = L.ntz[l];
    }
  };
  Group512 g0 = load_group512(L, 0), g1 = load_group512(L, 1);
  while (nactive > 0) {
    const bool s0 = step_group512(g0, L, 0, c.occ_padded);
    const bool s1 = step_group512(g1, L, 1, c.occ_padded);
    if (s0) { handle(0); g0 = load_group512(L, 0); }
    if (s1) { handle(1); g1 = load_group512(L, 1); }
  }
}

bool cpu_has_avx512() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return has;
}

bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  }();
  return has;
}
#endif

void cast_impl(const GridSpec& grid, const uint8_t* sem_a, const uint8_t* sem_b, uint8_t free_id,
               const std::vector<Eigen::Vector3d>& origins, const RayPattern& pattern, const RayCastOptions& opt,
               std::vector<RayHit>* out_a, std::vector<RayHit>* out_b) {
  check_inputs(grid, origins, pattern);
  const GridF g = grid_f(grid);
  const size_t nv = grid.num_voxels();
  std::vector<uint8_t> occ2(nv);
  const uint8_t planes = sem_b ? 3 : 1;
  for (size_t i = 0; i < nv; ++i)
    occ2[i] = static_cast<uint8_t>(occupied(sem_a[i], free_id) | (sem_b ? occupied(sem_b[i], free_id) << 1 : 0));
  const size_t nr = pattern.dirs.size();
  const size_t n = origins.size() * nr;
  out_a->resize(n);
  if (out_b) out_b->resize(n);
  CastCtx c{&g, occ2.data(), nullptr, planes, &origins, &pattern, &opt,
            sem_a, sem_b, out_a->data(), out_b ? out_b->data() : nullptr, nr};
  bool simd = false;
#if HOCC_RAY_AVX2
  simd = opt.simd && cpu_has_avx2() && int64_t(g.dims[0]) + g.dims[1] + g.dims[2] <= opt.max_step;
  const bool avx512 = simd && opt.avx512 && cpu_has_avx512();
  std::vector<uint8_t> padded;
  if (simd) {
    // bits 0/1 occupancy as occ2, bit 2 (kOutside) on the one-voxel border; + 4 bytes for the gather
    const int X = g.dims[0], Y = g.dims[1], Z = g.dims[2];
    const size_t PY = Y + 2, PZ = Z + 2;
    padded.assign((X + 2) * PY * PZ + 4, kOutside);
    for (int x = 0; x < X; ++x)
      for (int y = 0; y < Y; ++y) {
        uint8_t* dst = &padded[((x + 1) * PY + (y + 1)) * PZ + 1];
        const uint8_t* src = &occ2[(size_t(x) * Y + y) * Z];
        std::copy(src, src + Z, dst);
      }
    c.occ_padded = padded.data();
  }
#endif
  // Chunks of 2048 rays: both cores stay busy when rays differ in length.
  parallel_for(n, opt.threads, 2048, [&](size_t b, size_t e) {
#if HOCC_RAY_AVX2
    if (simd && avx512) { cast_range_avx512(c, b, e); return; }
    if (simd) { cast_range_avx2(c, b, e); return; }
#endif
    (void)simd;
    cast_range_scalar(c, b, e);
  });
}

}  // namespace

RayPattern RayPattern::sparseocc() {
  std::vector<double> pitch;
  for (int k = 0; k < 10; ++k) pitch.push_back(-(kPi / 2 - std::atan(k + 1.0)));
  while (pitch.back() < 0.21) {
    const double delta = pitch[pitch.size() - 1] - pitch[pitch.size() - 2];
    pitch.push_back(pitch.back() + delta);
  }
  std::vector<double> az;
  // np.deg2rad(a) = a * (pi / 180)
  for (int a = 0; a < 360; ++a) az.push_back(a * (kPi / 180.0));
  return from_angles("sparseocc", pitch, az);
}

RayPattern RayPattern::from_angles(const std::string& name, const std::vector<double>& pitches_rad,
                                   const std::vector<double>& azimuths_rad) {
  RayPattern p;
  p.name = name;
  p.dirs.reserve(pitches_rad.size() * azimuths_rad.size());
  for (double pt : pitches_rad)
    for (double a : azimuths_rad) {
      const double x = std::cos(pt) * std::cos(a);
      const double y = std::cos(pt) * std::sin(a);
      const double z = std::sin(pt);
      p.dirs.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  return p;
}

RayPattern RayPattern::lidar_beams(const std::string& name, const std::vector<double>& elevations_deg,
                                   double azimuth_step_deg) {
  if (!(azimuth_step_deg > 0)) throw std::invalid_argument("lidar_beams: azimuth step must be > 0");
  std::vector<double> pitch, az;
  for (double e : elevations_deg) pitch.push_back(e * (kPi / 180.0));
  const int n = static_cast<int>(std::llround(std::ceil(360.0 / azimuth_step_deg - 1e-9)));
  for (int i = 0; i < n; ++i) az.push_back(i * azimuth_step_deg * (kPi / 180.0));
  return from_angles(name, pitch, az);
}

RaySetup setup_ray(const GridSpec& grid, const Eigen::Vector3d& origin_m, const Eigen::Vector3f& dir,
                   const RayCastOptions& opt) {
  return setup_from(grid_f(grid), origin_m, dir, opt);
}

std::vector<RayHit> cast_rays_reference(const GridSpec& grid, const uint8_t* sem, uint8_t free_id,
                                        const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern,
                                        const RayCastOptions& opt) {
  check_inputs(grid, origins_m, pattern);
  const GridF g = grid_f(grid);
  const int vxsize = g.dims[0], vysize = g.dims[1], vzsize = g.dims[2];
  // sigma as the kernel receives it (float tensor of the occupancy values)
  std::vector<float> sigma(grid.num_voxels());
  for (size_t i = 0; i < sigma.size(); ++i)
    sigma[i] = sem[i] < free_id ? 1.f : (sem[i] == free_id ? 0.f : static_cast<float>(sem[i]));
  const int max_d = opt.max_step + 2;
  std::vector<int> path(3 * max_d);
  std::vector<double> csd(max_d), p(max_d), d(max_d);
  std::vector<RayHit> out;
  out.reserve(origins_m.size() * pattern.dirs.size());
  for (const auto& o : origins_m) {
    for (const auto& dir : pattern.dirs) {
      const RaySetup s = setup_from(g, o, dir, opt);
      int vx = s.v[0], vy = s.v[1], vz = s.v[2];
      double tMaxX = s.t_max[0], tMaxY = s.t_max[1], tMaxZ = s.t_max[2];
      const double tDeltaX = s.t_delta[0], tDeltaY = s.t_delta[1], tDeltaZ = s.t_delta[2];
      const int stepX = s.step[0], stepY = s.step[1], stepZ = s.step[2];
      int step = 0, count = 0;
      double last_d = 0.0;
      bool was_inside = false;
      while (true) {
        const bool inside = (0 <= vx && vx < vxsize) && (0 <= vy && vy < vysize) && (0 <= vz && vz < vzsize);
        if (inside) {
          was_inside = true;
          path[3 * count] = vx; path[3 * count + 1] = vy; path[3 * count + 2] = vz;
        } else if (was_inside) {
          break;
        }
        double _d = 0.0;
        if (tMaxX < tMaxY) {
          if (tMaxX < tMaxZ) { _d = tMaxX; vx += stepX; tMaxX += tDeltaX; }
          else { _d = tMaxZ; vz += stepZ; tMaxZ += tDeltaZ; }
        } else {
          if (tMaxY < tMaxZ) { _d = tMaxY; vy += stepY; tMaxY += tDeltaY; }
          else { _d = tMaxZ; vz += stepZ; tMaxZ += tDeltaZ; }
        }
        if (inside) {
          const size_t fi = grid.flat(path[3 * count], path[3 * count + 1], path[3 * count + 2]);
          const double _sigma = sigma[fi];
          const double _delta = std::max(0.0, _d - last_d);
          const double sd = _sigma * _delta;
          if (count == 0) { csd[count] = sd; p[count] = 1 - std::exp(-sd); }
          else { csd[count] = csd[count - 1] + sd; p[count] = std::exp(-csd[count - 1]) - std::exp(-csd[count]); }
          d[count] = _d;
          count++;
        }
        last_d = _d;
        step++;
        if (step > opt.max_step) break;
      }
      RayHit h;
      if (count > 0) {
        double exp_d = d[count - 1];
        int x = path[3 * (count - 1)], y = path[3 * (count - 1) + 1], z = path[3 * (count - 1) + 2];
        for (int i = 0; i < count; ++i) {
          const size_t fi = grid.flat(path[3 * i], path[3 * i + 1], path[3 * i + 2]);
          if (sigma[fi] > 0.5) {
            exp_d = d[i];
            x = path[3 * i]; y = path[3 * i + 1]; z = path[3 * i + 2];
            break;
          }
        }
        h.voxel = static_cast<uint32_t>(grid.flat(x, y, z));
        h.depth_m = depth_m(exp_d, g.voxel_f);
        h.entered = 1;
      } else {
        h.voxel = 0;
        h.depth_m = depth_m(-1.0, g.voxel_f);
        h.entered = 0;
      }
      h.label = sem[h.voxel];
      out.push_back(h);
    }
  }
  return out;
}

std::vector<RayHit> cast_rays(const GridSpec& grid, const uint8_t* sem, uint8_t free_id,
                              const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern,
                              const RayCastOptions& opt) {
  std::vector<RayHit> out;
  cast_impl(grid, sem, nullptr, free_id, origins_m, pattern, opt, &out, nullptr);
  return out;
}

void cast_rays_pair(const GridSpec& grid, const uint8_t* sem_gt, const uint8_t* sem_pred, uint8_t free_id,
                    const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern,
                    const RayCastOptions& opt, std::vector<RayHit>& out_gt, std::vector<RayHit>& out_pred) {
  cast_impl(grid, sem_gt, sem_pred, free_id, origins_m, pattern, opt, &out_gt, &out_pred);
}

Eigen::Matrix3d pyquaternion_rotation(const Eigen::Vector4d& q_in) {
  Eigen::Vector4d q = q_in;
  const double n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (!(std::abs(1.0 - n2) < 1e-14)) {
    const double n = std::sqrt(n2);
    if (n > 0) q = q / n;
  }
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double Q[4][4] = {{w, -x, -y, -z}, {x, w, -z, y}, {y, z, w, -x}, {z, -y, x, w}};
  const double B[4][4] = {{w, -x, -y, -z}, {x, w, z, -y}, {y, -z, w, x}, {z, y, -x, w}};
  Eigen::Matrix3d R;
  for (int r = 1; r < 4; ++r)
    for (int c = 1; c < 4; ++c) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += Q[r][k] * B[c][k];  // (Q . Bbar^T)[r][c]
      R(r - 1, c - 1) = s;
    }
  return R;
}

Eigen::Matrix4d pose_matrix(const Eigen::Vector3d& t_m, const Eigen::Vector4d& q_wxyz) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = pyquaternion_rotation(q_wxyz);
  m.block<3, 1>(0, 3) = t_m;
  return m;
}

std::vector<Eigen::Vector3d> ego_pose_origins(const std::vector<Eigen::Matrix4d>& G, size_t i,
                                              const Eigen::Matrix4d& E, double limit_m, size_t max_origins) {
  if (i >= G.size()) throw std::invalid_argument("ego_pose_origins: frame index out of range");
  const Eigen::Matrix4d Gi_inv = G[i].partialPivLu().inverse();
  std::vector<Eigen::Vector3d> cands;
  for (size_t j = 0; j < G.size(); ++j) {
    Eigen::Vector3d p(0, 0, 0);
    if (j != i) {
      const Eigen::Matrix4d rel = Gi_inv * G[j];
      for (int a = 0; a < 3; ++a) p[a] = static_cast<double>(static_cast<float>(rel(a, 3)));
    }
    Eigen::Vector3d q;
    for (int r = 0; r < 3; ++r) q[r] = ((E(r, 0) * p[0] + E(r, 1) * p[1]) + E(r, 2) * p[2]) + E(r, 3);
    if (std::abs(q.x()) < limit_m && std::abs(q.y()) < limit_m) cands.push_back(q);
  }
  if (max_origins > 0 && cands.size() > max_origins) {
    // numpy: linspace(0, n-1, m) = arange(m) * ((n-1)/(m-1)), last = n-1 exactly; then round half even
    const double stop = static_cast<double>(cands.size() - 1);
    const double step = stop / static_cast<double>(max_origins - 1);
    std::vector<Eigen::Vector3d> sub;
    for (size_t k = 0; k < max_origins; ++k) {
      const double x = (k + 1 == max_origins) ? stop : static_cast<double>(k) * step;
      sub.push_back(cands[static_cast<size_t>(std::nearbyint(x))]);
    }
    cands = std::move(sub);
  }
  return cands;
}

}  // namespace hocc::metrics
