// Public entry points of the ray caster (ray_cast.h): ray patterns, the reference port, the
// scalar fast path and the dispatch to the SIMD kernels (ray_cast_simd.cpp). Ray origins from
// poses are in ray_origins.cpp.
#include "metrics/ray_cast.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/parallel.h"
#include "core/transform.h"
#include "metrics/ray_cast_detail.h"

namespace hocc::metrics {

namespace detail {

RaySetup setup_from(const GridF& g, const Eigen::Vector3d& o, const Eigen::Vector3f& dir, const RayCastOptions& opt) {
  return setup_from_impl(g, o, dir, opt);
}

namespace {

// Fast traversal of one ray for up to two occupancy bit planes (bit 0 and bit 1 of occ2).
// Stops as soon as every requested plane has its first occupied voxel. noinline: inlined into
// cast_one_scalar, GCC -O2 made the scalar fast path about 5% slower.
__attribute__((noinline)) void traverse(const RaySetup& s, const GridF& g, const uint8_t* occ2, uint8_t planes,
                                        int max_step, uint32_t hit_voxel[2], double hit_dist[2], bool& entered) {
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
        if (o & 1) {
          hit_voxel[0] = last_voxel;
          hit_dist[0] = dist;
        }
        if (o & 2) {
          hit_voxel[1] = last_voxel;
          hit_dist[1] = dist;
        }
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
      if (was_inside) {
        hit_voxel[p] = last_voxel;
        hit_dist[p] = last_dist;
      } else {
        hit_voxel[p] = 0;
        hit_dist[p] = -1.0;
      }
    }
  }
}

}  // namespace

void cast_one_scalar(const CastCtx& c, size_t k, const RaySetup& s) {
  uint32_t hv[2];  // traverse fills the planes it is asked for (write_rows reads no other)
  double hd[2];
  bool entered;
  traverse(s, *c.g, c.occ2, c.planes, c.opt->max_step, hv, hd, entered);
  write_rows(c, k, hv, hd, entered);
}

}  // namespace detail

namespace {

using detail::CastCtx;
using detail::GridF;

// double(float32(x)). Why volatile: GCC 12.2 at -O2 vectorises grid_f's x and y conversions as a
// pair and, in some inlined copies (setup_ray, cast_rays_reference) but not in others
// (cast_impl), folds the double -> float -> double round trip away: for a min_m that is not a
// float32 value the reference port and the fast path took different grid corners.
inline double float32_of(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

// The grid as the reference kernel receives it (float32 corner and voxel size).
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

// Occupancy as the kernel sees it: sigma = 1 below free, 0 at free, float(sem) above free; a
// voxel counts as occupied when sigma > 0.5, i.e. exactly when sem != free.
inline bool occupied(uint8_t s, uint8_t free_id) { return s != free_id; }

void check_inputs(const GridSpec& grid, const std::vector<Eigen::Vector3d>& origins, const RayPattern& p) {
  if (grid.dims.minCoeff() <= 0) throw std::invalid_argument("ray casting: empty grid");
  if (grid.num_voxels() >= (size_t(1) << 32)) throw std::invalid_argument("ray casting: grid too large");
  (void)origins;
  (void)p;
}

void cast_range_scalar(const CastCtx& c, size_t b, size_t e) {
  for (size_t k = b; k < e; ++k) detail::cast_one_scalar(c, k, detail::setup_of(c, k));
}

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
  CastCtx c{&g,
            occ2.data(),
            nullptr,
            planes,
            &origins,
            &pattern,
            &opt,
            sem_a,
            sem_b,
            out_a->data(),
            out_b ? out_b->data() : nullptr,
            nr};
  bool simd = false;
#if HOCC_RAY_AVX2
  simd = opt.simd && detail::cpu_has_avx2() && int64_t(g.dims[0]) + g.dims[1] + g.dims[2] <= opt.max_step;
  const bool avx512 = simd && opt.avx512 && detail::cpu_has_avx512();
  std::vector<uint8_t> padded;
  if (simd) {
    padded = detail::pad_occupancy(g, occ2.data());
    c.occ_padded = padded.data();
  }
#endif
  // Chunks of 2048 rays: both cores stay busy when rays differ in length.
  parallel_for(n, opt.threads, 2048, [&](size_t b, size_t e) {
#if HOCC_RAY_AVX2
    if (simd && avx512) {
      detail::cast_range_avx512(c, b, e);
      return;
    }
    if (simd) {
      detail::cast_range_avx2(c, b, e);
      return;
    }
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
  return detail::setup_from(grid_f(grid), origin_m, dir, opt);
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
      const RaySetup s = detail::setup_from(g, o, dir, opt);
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
          path[3 * count] = vx;
          path[3 * count + 1] = vy;
          path[3 * count + 2] = vz;
        } else if (was_inside) {
          break;
        }
        double _d = 0.0;
        if (tMaxX < tMaxY) {
          if (tMaxX < tMaxZ) {
            _d = tMaxX;
            vx += stepX;
            tMaxX += tDeltaX;
          } else {
            _d = tMaxZ;
            vz += stepZ;
            tMaxZ += tDeltaZ;
          }
        } else {
          if (tMaxY < tMaxZ) {
            _d = tMaxY;
            vy += stepY;
            tMaxY += tDeltaY;
          } else {
            _d = tMaxZ;
            vz += stepZ;
            tMaxZ += tDeltaZ;
          }
        }
        if (inside) {
          const size_t fi = grid.flat(path[3 * count], path[3 * count + 1], path[3 * count + 2]);
          const double _sigma = sigma[fi];
          const double _delta = std::max(0.0, _d - last_d);
          const double sd = _sigma * _delta;
          if (count == 0) {
            csd[count] = sd;
            p[count] = 1 - std::exp(-sd);
          } else {
            csd[count] = csd[count - 1] + sd;
            p[count] = std::exp(-csd[count - 1]) - std::exp(-csd[count]);
          }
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
            x = path[3 * i];
            y = path[3 * i + 1];
            z = path[3 * i + 2];
            break;
          }
        }
        h.voxel = static_cast<uint32_t>(grid.flat(x, y, z));
        h.depth_m = detail::depth_m(exp_d, g.voxel_f);
        h.entered = 1;
      } else {
        h.voxel = 0;
        h.depth_m = detail::depth_m(-1.0, g.voxel_f);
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
                    const std::vector<Eigen::Vector3d>& origins_m, const RayPattern& pattern, const RayCastOptions& opt,
                    std::vector<RayHit>& out_gt, std::vector<RayHit>& out_pred) {
  cast_impl(grid, sem_gt, sem_pred, free_id, origins_m, pattern, opt, &out_gt, &out_pred);
}

}  // namespace hocc::metrics
