// The SIMD kernels of the fast ray casting path (see ray_cast_detail.h, ray_cast.h): a vectorised
// set-up of batches of rays, and the lane kernels that traverse 4 (AVX2) or 8 (AVX-512) rays per
// vector with two vectors in flight. They produce the same rows as the scalar fast path bit for bit.
//
// Only the functions that use intrinsics carry __attribute__((target(...))); the lane bookkeeping
// (LaneDriver) is plain C++ with the default target, shared by both widths. The hot loops stay in
// the target-attributed entry points because GCC does not inline a target-attributed
// always_inline function (step_group) into a function without that target.
#include "metrics/ray_cast_detail.h"

#if HOCC_RAY_AVX2

#include <immintrin.h>

#include <algorithm>

namespace hocc::metrics::detail {

namespace {

__attribute__((target("avx2,fma"))) RaySetup setup_from_fma(const GridF& g, const Eigen::Vector3d& o,
                                                            const Eigen::Vector3f& dir, const RayCastOptions& opt) {
  return setup_from_impl(g, o, dir, opt);
}

// Set-up of a batch of rays, SoA, for the lane kernels.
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
    for (int j = 0; j < n; ++j)
      store_setup(B, j, setup_from_fma(*c.g, (*c.origins)[(k0 + j) / c.nr], c.pattern->dirs[(k0 + j) % c.nr], opt));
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
      const __m256d ev =
          _mm256_cvtps_pd(_mm256_cvtpd_ps(_mm256_div_pd(_mm256_sub_pd(_mm256_add_pd(da, oa), mn), voxel)));
      r[a] = _mm256_sub_pd(ev, ov[a]);
    }
    const __m256d len =
        _mm256_sqrt_pd(_mm256_fmadd_pd(r[2], r[2], _mm256_fmadd_pd(r[1], r[1], _mm256_mul_pd(r[0], r[0]))));
    const int m = std::min(4, n - j);
    for (int a = 0; a < 3; ++a) {
      const __m256d d = _mm256_div_pd(r[a], len);
      const __m128i v = _mm256_cvttpd_epi32(ov[a]);
      const __m256d ge = _mm256_cmp_pd(d, zero, _CMP_GE_OQ);  // step = d >= 0 ? 1 : -1
      const __m256d stepd = _mm256_blendv_pd(_mm256_set1_pd(-1.0), one, ge);
      const __m256d next = _mm256_add_pd(_mm256_cvtepi32_pd(v), _mm256_and_pd(ge, one));
      const __m256d nz = _mm256_cmp_pd(d, zero, _CMP_NEQ_UQ);  // d != 0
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

// The lane kernels: four rays per AVX2 vector, eight per AVX-512 vector (one double lane each),
// two vectors in flight so that their dependency chains (compare -> select -> add of tMax)
// overlap. Every lane performs exactly the scalar kernel's operations on its own ray: the same
// strict '<' compares, the same tMax += tDelta additions in the same order (the sum is computed
// and then selected, never "+ 0.0"), so the rows are bit-identical. Occupancy is gathered from a
// byte grid padded by one voxel on every side: bits 0/1 = voxel occupied in grid a/b, bit 2 =
// outside (the padding), so one gather tests both grids and the exit; the gather is off the tMax
// chain. A lane whose voxel is occupied in a needed grid or lies outside drops to the scalar
// bookkeeping, which records hits, writes the rows of finished rays and refills the lane with
// the next ray.
//
// Only rays whose origin voxel is inside the grid take this path (they are inside from the first
// step and finish when they first step out, at most X+Y+Z-2 steps later, so MAX_STEP cannot
// trigger when X+Y+Z <= max_step); all other rays run the scalar traversal.
constexpr int kGroups = 2;  // vectors in flight
constexpr int32_t kOutside = 4;

template <int kSlots>
struct alignas(64) LaneStateT {
  double tx[kSlots], ty[kSlots], tz[kSlots];
  double dx[kSlots], dy[kSlots], dz[kSlots];
  int64_t idx[kSlots], sx[kSlots], sy[kSlots], sz[kSlots];  // padded index, signed strides
  int64_t pidx[kSlots];  // previous voxel (padded index) and the distance at which it was left
  double pdist[kSlots];
  double dist[kSlots];   // exit distance of voxel idx (slow path only)
  int64_t nidx[kSlots];  // state after the step (slow path only)
  double ntx[kSlots], nty[kSlots], ntz[kSlots];
  int32_t need[kSlots];  // planes still without a hit | kOutside; 0 = parked slot
  int32_t occ[kSlots];
  size_t ray[kSlots];
  uint32_t hv[kSlots][2];
  double hd[kSlots][2];
  bool active[kSlots];
};

// The scalar side of both lane kernels, the same for every vector width kLanes: it loads rays
// into the kLanes * kGroups slots of L and does the bookkeeping of a group after a slow step.
// Plain C++ (default target), called from the target-attributed hot loops.
template <int kLanes>
class LaneDriver {
 public:
  static constexpr int kSlots = kLanes * kGroups;
  LaneStateT<kSlots> L;
  int nactive = 0;  // slots holding a ray; the kernel is done at 0

  LaneDriver(const CastCtx& c, size_t b, size_t e)
      : c_(c),
        X_(c.g->dims[0]),
        Y_(c.g->dims[1]),
        Z_(c.g->dims[2]),
        PY_(Y_ + 2),
        PZ_(Z_ + 2),
        stride_{PY_ * PZ_, PZ_, 1},
        PYZ32_(static_cast<uint32_t>(PY_ * PZ_)),
        PZ32_(static_cast<uint32_t>(PZ_)),
        next_(b),
        e_(e) {
    for (int l = 0; l < kSlots; ++l) {
      refill(l);
      nactive += L.active[l];
    }
  }

  // Scalar bookkeeping of the lanes of group gi after a slow step.
  void handle(int gi) {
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
        if (!(L.need[l] & 3)) {
          finish(l);
          continue;
        }
      }
      // the lane goes on: commit its step
      L.pidx[l] = L.idx[l];
      L.pdist[l] = L.dist[l];
      L.idx[l] = L.nidx[l];
      L.tx[l] = L.ntx[l];
      L.ty[l] = L.nty[l];
      L.tz[l] = L.ntz[l];
    }
  }

 private:
  // padded index -> x-major index of the grid (32-bit divisions)
  uint32_t unpad(int64_t p) const {
    const uint32_t q = static_cast<uint32_t>(p);
    const uint32_t x = q / PYZ32_ - 1, rem = q % PYZ32_;
    const uint32_t y = rem / PZ32_ - 1, z = rem % PZ32_ - 1;
    return (x * uint32_t(Y_) + y) * uint32_t(Z_) + z;
  }

  // Loads the next ray that starts inside the grid into slot l (others are cast scalar here);
  // parks the slot (need = 0: never leaves the fast loop, never moves) when the range is done.
  void refill(int l) {
    while (next_ < e_) {
      if (bpos_ == bn_) {
        bn_ = static_cast<int>(std::min<size_t>(kBatch, e_ - next_));
        setup_batch(c_, next_, bn_, B_);
        bpos_ = 0;
      }
      const size_t k = next_++;
      const int j = bpos_++;
      if (!(unsigned(B_.v[0][j]) < unsigned(X_) && unsigned(B_.v[1][j]) < unsigned(Y_) &&
            unsigned(B_.v[2][j]) < unsigned(Z_))) {
        cast_one_scalar(c_, k, setup_of(c_, k));
        continue;
      }
      RaySetup s;
      for (int a = 0; a < 3; ++a) {
        s.t_max[a] = B_.t_max[a][j];
        s.t_delta[a] = B_.t_delta[a][j];
        s.v[a] = B_.v[a][j];
        s.step[a] = B_.step[a][j];
      }
      L.tx[l] = s.t_max[0];
      L.ty[l] = s.t_max[1];
      L.tz[l] = s.t_max[2];
      L.dx[l] = s.t_delta[0];
      L.dy[l] = s.t_delta[1];
      L.dz[l] = s.t_delta[2];
      L.idx[l] = ((s.v[0] + 1) * PY_ + (s.v[1] + 1)) * PZ_ + (s.v[2] + 1);
      L.sx[l] = stride_[0] * s.step[0];
      L.sy[l] = stride_[1] * s.step[1];
      L.sz[l] = stride_[2] * s.step[2];
      L.pidx[l] = L.idx[l];
      L.pdist[l] = 0;
      L.need[l] = c_.planes | kOutside;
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
  }

  void finish(int l) {
    if (c_.planes == 1) L.hv[l][1] = 0, L.hd[l][1] = -1.0;
    write_rows(c_, L.ray[l], L.hv[l], L.hd[l], true);
    refill(l);
    if (!L.active[l]) --nactive;
  }

  const CastCtx& c_;
  const int X_, Y_, Z_;
  const int64_t PY_, PZ_;    // padded grid: (X+2) x (Y+2) x (Z+2), x-major
  const int64_t stride_[3];  // padded strides of x, y, z
  const uint32_t PYZ32_, PZ32_;
  size_t next_, e_;  // rays next_ .. e_-1 are still to load
  SetupBatch B_;     // set-ups of rays next_ - bpos_ .. next_ - bpos_ + bn_ - 1
  int bpos_ = 0, bn_ = 0;
};

// ---- AVX2: 4 lanes per vector, blends ----

constexpr int kLanes256 = 4;
using Avx2Driver = LaneDriver<kLanes256>;
using Avx2State = LaneStateT<Avx2Driver::kSlots>;

struct Group {
  __m256d tx, ty, tz, pdist;
  __m256i idx, pidx;
  __m128i need;
};

__attribute__((target("avx2"), always_inline)) inline Group load_group(const Avx2State& L, int gi) {
  const int o = gi * kLanes256;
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
__attribute__((target("avx2"), always_inline)) inline bool step_group(Group& G, Avx2State& L, int gi,
                                                                      const uint8_t* occ) {
  const int o = gi * kLanes256;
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

// ---- AVX-512: 8 lanes per vector, masks ----

// AVX-512 variant of the same kernel: 8 rays per vector, mask registers instead of blends; the
// masked adds leave the other lanes' tMax untouched (no "+ 0.0"), so the values are the same.
constexpr int kLanes512 = 8;
using Avx512Driver = LaneDriver<kLanes512>;
using Avx512State = LaneStateT<Avx512Driver::kSlots>;

struct Group512 {
  __m512d tx, ty, tz, pdist;
  __m512i idx, pidx;
  __m256i need;
};

__attribute__((target("avx512f,avx2,fma"), always_inline)) inline Group512 load_group512(const Avx512State& L, int gi) {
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

__attribute__((target("avx512f,avx2,fma"), always_inline)) inline bool step_group512(Group512& G, Avx512State& L,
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
  const __m512i sel =
      _mm512_mask_blend_epi64(cx, _mm512_mask_blend_epi64(cy, _mm512_load_si512(L.sz + o), _mm512_load_si512(L.sy + o)),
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

}  // namespace

__attribute__((target("avx2"))) void cast_range_avx2(const CastCtx& c, size_t b, size_t e) {
  Avx2Driver D(c, b, e);
  Group g0 = load_group(D.L, 0), g1 = load_group(D.L, 1);
  while (D.nactive > 0) {
    const bool s0 = step_group(g0, D.L, 0, c.occ_padded);
    const bool s1 = step_group(g1, D.L, 1, c.occ_padded);
    if (s0) {
      D.handle(0);
      g0 = load_group(D.L, 0);
    }
    if (s1) {
      D.handle(1);
      g1 = load_group(D.L, 1);
    }
  }
}

__attribute__((target("avx512f,avx2,fma"))) void cast_range_avx512(const CastCtx& c, size_t b, size_t e) {
  Avx512Driver D(c, b, e);
  Group512 g0 = load_group512(D.L, 0), g1 = load_group512(D.L, 1);
  while (D.nactive > 0) {
    const bool s0 = step_group512(g0, D.L, 0, c.occ_padded);
    const bool s1 = step_group512(g1, D.L, 1, c.occ_padded);
    if (s0) {
      D.handle(0);
      g0 = load_group512(D.L, 0);
    }
    if (s1) {
      D.handle(1);
      g1 = load_group512(D.L, 1);
    }
  }
}

// Bits 0/1 occupancy as occ2, bit 2 (kOutside) on the one-voxel border; + 4 bytes so that the
// 32-bit gather of the last voxel stays inside the buffer.
std::vector<uint8_t> pad_occupancy(const GridF& g, const uint8_t* occ2) {
  const int X = g.dims[0], Y = g.dims[1], Z = g.dims[2];
  const size_t PY = Y + 2, PZ = Z + 2;
  std::vector<uint8_t> padded((X + 2) * PY * PZ + 4, kOutside);
  for (int x = 0; x < X; ++x)
    for (int y = 0; y < Y; ++y) {
      uint8_t* dst = &padded[((x + 1) * PY + (y + 1)) * PZ + 1];
      const uint8_t* src = &occ2[(size_t(x) * Y + y) * Z];
      std::copy(src, src + Z, dst);
    }
  return padded;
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

}  // namespace hocc::metrics::detail

#endif  // HOCC_RAY_AVX2
