// Camera and LiDAR simulation.
#include "data/sim/sensors.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/config.h"
#include "core/error.h"
#include "core/parallel.h"

namespace hocc::sim {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

inline uint64_t mix(uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline float u01(uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }
/// Approximately standard normal from one hash: the sum of its four 16-bit fields as uniforms
/// (Irwin-Hall, variance matched); cheap enough for per-pixel sensor noise.
inline float gauss(uint64_t h) {
  const float s = float((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48)) * (1.0f / 65536.0f);
  return (s - 2.0f) * 1.7320508f;
}

/// Value noise on a 2D integer lattice, bilinear, in [0, 1].
float lattice(int x, int y, uint32_t seed) {
  return u01(mix((uint64_t(uint32_t(x)) << 32 | uint32_t(y)) ^ (uint64_t(seed) << 17)));
}
float vnoise(float x, float y, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  float sx = x - fx, sy = y - fy;
  sx = sx * sx * (3 - 2 * sx);
  sy = sy * sy * (3 - 2 * sy);
  const float a = lattice(ix, iy, seed), b = lattice(ix + 1, iy, seed), c = lattice(ix, iy + 1, seed),
              d = lattice(ix + 1, iy + 1, seed);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

Eigen::Vector3f hsv(float h, float s, float v) {
  h = h - std::floor(h);
  const float c = v * s, x = c * (1 - std::abs(std::fmod(h * 6, 2.0f) - 1)), m = v - c;
  Eigen::Vector3f r;
  switch (static_cast<int>(h * 6) % 6) {
    case 0: r = {c, x, 0}; break;
    case 1: r = {x, c, 0}; break;
    case 2: r = {0, c, x}; break;
    case 3: r = {0, x, c}; break;
    case 4: r = {x, 0, c}; break;
    default: r = {c, 0, x}; break;
  }
  return r.array() + m;
}

uint8_t to_srgb8(float lin) {
  // Gamma 2.2 through a table (the hot loop of shading).
  static const std::vector<uint8_t> lut = [] {
    std::vector<uint8_t> t(4097);
    for (int i = 0; i <= 4096; ++i) t[i] = static_cast<uint8_t>(std::lround(255.0 * std::pow(i / 4096.0, 1 / 2.2)));
    return t;
  }();
  const int i = static_cast<int>(std::clamp(lin, 0.0f, 1.0f) * 4096.0f + 0.5f);
  return lut[i];
}
}  // namespace

double hash_uniform(uint64_t seed, uint64_t index) {
  return double(mix(mix(seed) ^ index) >> 11) * (1.0 / 9007199254740992.0);
}

Eigen::Vector3f albedo(Material m, uint32_t sd, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  // Planar texture coordinates from the dominant normal axis (walls: along-wall and height).
  const Eigen::Vector3f an = n.cwiseAbs();
  float u, v;
  if (an.z() >= an.x() && an.z() >= an.y()) {
    u = p.x();
    v = p.y();
  } else if (an.x() >= an.y()) {
    u = p.y();
    v = p.z();
  } else {
    u = p.x();
    v = p.z();
  }
  const float r0 = u01(mix(sd)), r1 = u01(mix(sd ^ 0x55)), r2 = u01(mix(sd ^ 0xAA));
  switch (m) {
    case Material::kPaint: {  // pastel wall paint, faint roller texture
      const Eigen::Vector3f base = hsv(r0, 0.12f + 0.2f * r1, 0.75f + 0.2f * r2);
      return base * (0.95f + 0.05f * vnoise(u * 3, v * 3, sd));
    }
    case Material::kWood: {  // brown with grain along u
      const Eigen::Vector3f base = hsv(0.07f + 0.03f * r0, 0.5f + 0.2f * r1, 0.35f + 0.35f * r2);
      const float grain = 0.8f + 0.2f * std::sin(u * 35.0f + 6.0f * vnoise(u * 1.5f, v * 12.0f, sd));
      return base * grain;
    }
    case Material::kTiles: {  // square tiles with grout
      const float s = 0.3f + 0.3f * r0;
      const float fu = u / s - std::floor(u / s), fv = v / s - std::floor(v / s);
      const float g = 0.012f / s;
      if (fu < g || fv < g) return Eigen::Vector3f(0.35f, 0.35f, 0.33f);
      const float var = lattice(static_cast<int>(std::floor(u / s)), static_cast<int>(std::floor(v / s)), sd);
      return hsv(r1, 0.1f + 0.1f * r2, 0.6f + 0.25f * r2) * (0.92f + 0.08f * var);
    }
    case Material::kGlass: return {0.55f, 0.7f, 0.78f};
    case Material::kFabric: {  // saturated cloth with a weave
      const Eigen::Vector3f base = hsv(r0, 0.35f + 0.4f * r1, 0.25f + 0.55f * r2);
      const float w = 0.88f + 0.12f * (0.5f + 0.5f * std::sin(u * 90.0f) * std::sin(v * 90.0f));
      return base * w;
    }
    case Material::kFoliage: {
      const float nz = vnoise(u * 12, v * 12, sd) * 0.6f + vnoise(u * 40, v * 40, sd ^ 7) * 0.4f;
      return hsv(0.25f + 0.08f * r0, 0.6f + 0.2f * r1, 0.2f + 0.3f * nz);
    }
    case Material::kMetal:
      return Eigen::Vector3f::Constant(0.45f + 0.3f * r0) * (0.95f + 0.05f * vnoise(u * 50, v * 2, sd));
    case Material::kPlastic: return hsv(r0, 0.6f + 0.3f * r1, 0.5f + 0.4f * r2);
    case Material::kSkin: return hsv(0.06f + 0.02f * r0, 0.3f + 0.3f * r1, 0.35f + 0.5f * r2);
    case Material::kAsphalt: return Eigen::Vector3f::Constant(0.12f + 0.06f * vnoise(u * 20, v * 20, sd));
    case Material::kConcrete: return Eigen::Vector3f(0.5f, 0.5f, 0.48f) * (0.85f + 0.15f * vnoise(u * 4, v * 4, sd));
    case Material::kGrass: return hsv(0.27f, 0.6f, 0.25f + 0.15f * vnoise(u * 15, v * 15, sd));
    case Material::kBark: return Eigen::Vector3f(0.25f, 0.17f, 0.1f) * (0.7f + 0.3f * vnoise(u * 3, v * 25, sd));
    case Material::kScreen: return {0.03f, 0.03f, 0.04f};
    case Material::kCeramic: return hsv(r0, 0.05f + 0.1f * r1, 0.8f + 0.15f * r2);
    case Material::kCardboard: return Eigen::Vector3f(0.6f, 0.45f, 0.28f) * (0.85f + 0.15f * r0);
    case Material::kRubber: return {0.05f, 0.05f, 0.05f};
    case Material::kPaving: {
      const float fu = u / 0.3f - std::floor(u / 0.3f), fv = v / 0.15f - std::floor(v / 0.15f);
      if (fu < 0.04f || fv < 0.08f) return {0.3f, 0.3f, 0.3f};
      return Eigen::Vector3f(0.55f, 0.52f, 0.5f) * (0.9f + 0.1f * vnoise(u * 8, v * 8, sd));
    }
    default: return {0.5f, 0.5f, 0.5f};
  }
}

CameraSimParams CameraSimParams::from_config(const ConfigNode& n) {
  CameraSimParams p;
  p.noise_sigma = n.get<double>("noise_sigma", p.noise_sigma);
  p.shadows = n.get<bool>("shadows", p.shadows);
  p.exposure = n.get<double>("exposure", p.exposure);
  p.vignetting = n.get<double>("vignetting", p.vignetting);
  n.finish();
  if (!(p.noise_sigma >= 0 && p.noise_sigma <= 50)) n.fail_key("noise_sigma", "expected [0, 50] 8-bit levels");
  if (!(p.exposure > 0 && p.exposure <= 10)) n.fail_key("exposure", "expected (0, 10]");
  if (!(p.vignetting >= 0 && p.vignetting < 1)) n.fail_key("vignetting", "expected [0, 1)");
  return p;
}

LidarSimParams LidarSimParams::from_config(const ConfigNode& n) {
  LidarSimParams p;
  auto prob = [&](const char* k, double& v) {
    v = n.get<double>(k, v);
    if (!(v >= 0 && v <= 1)) n.fail_key(k, "expected a probability in [0, 1]");
  };
  prob("dropout_prob", p.dropout_prob);
  prob("glass_return_prob", p.glass_return_prob);
  prob("dark_dropout", p.dark_dropout);
  p.intensity_noise = n.get<double>("intensity_noise", p.intensity_noise);
  if (!(p.intensity_noise >= 0 && p.intensity_noise < 1)) n.fail_key("intensity_noise", "expected [0, 1)");
  n.finish();
  return p;
}

cv::Mat render_camera(const RayCaster& caster, const Scene& scene, const CameraModel& cam, const RayTable& table,
                      const Transform& T, const CameraSimParams& P, uint64_t seed, RenderStats* stats,
                      std::vector<PixelHit>* hits_out, cv::Mat* self_mask) {
  const int W = cam.width, H = cam.height;
  if (table.width != W || table.height != H)
    throw std::logic_error("render_camera: ray table does not match the camera");
  cv::Mat img(H, W, CV_8UC3);
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f org = T.translation().cast<float>();
  const Eigen::Vector3f L = scene.light_dir.normalized();
  if (hits_out) hits_out->assign(size_t(W) * H, PixelHit{});
  if (self_mask) *self_mask = cv::Mat::zeros(H, W, CV_8UC1);
  // Work in 4 x 4 pixel tiles (one Embree packet of 16 coherent rays), rows of tiles in parallel.
  const int tx = (W + 3) / 4, ty = (H + 3) / 4;
  std::vector<double> cast_t(ty, 0), shade_t(ty, 0);
  const float diag2 = 0.25f * (float(W) * W + float(H) * H);
  parallel_for(ty, 0, 1, [&](size_t b, size_t e) {
    std::vector<Eigen::Vector3f> o(16 * tx), d(16 * tx), so(16 * tx);
    std::vector<Hit> h(16 * tx), h2;
    std::vector<int> pix(16 * tx);
    std::vector<uint8_t> occ(16 * tx);
    std::vector<Eigen::Vector3f> sdir(16 * tx, L);
    for (size_t row = b; row < e; ++row) {
      auto t0 = Clock::now();
      size_t n = 0;
      for (int t = 0; t < tx; ++t)
        for (int k = 0; k < 16; ++k) {
          const int u = 4 * t + (k & 3), v = 4 * int(row) + (k >> 2);
          if (u >= W || v >= H) continue;
          const int i = v * W + u;
          if (!table.valid[i]) {
            img.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 0);
            continue;
          }
          o[n] = org;
          d[n] = (R * table.rays[i]).normalized();
          pix[n] = i;
          ++n;
        }
      caster.intersect(n, o.data(), d.data(), 0.01f, 1e4f, h.data(), true);
      // Glass: look through it (one more layer) and mix in the tinted glass colour.
      std::vector<std::pair<size_t, Hit>> behind;
      for (size_t k = 0; k < n; ++k)
        if (h[k].hit() && h[k].material == static_cast<uint8_t>(Material::kGlass)) {
          Hit hb;
          float tn = h[k].t + 1e-4f;
          for (int l = 0; l < 4; ++l) {  // skip the pane's own back face
            caster.intersect1(o[k], d[k], tn, 1e4f, &hb);
            if (!(hb.hit() && hb.object == h[k].object && hb.material == h[k].material)) break;
            tn = hb.t + 1e-4f;
          }
          behind.emplace_back(k, hb);
        }
      // Shadow rays from lit surface points towards the key light.
      size_t ns = 0;
      std::vector<size_t> sidx;
      if (P.shadows) {
        for (size_t k = 0; k < n; ++k)
          if (h[k].hit() && h[k].normal.dot(L) > 0) {
            so[ns] = o[k] + d[k] * h[k].t + h[k].normal * 0.005f;
            sidx.push_back(k);
            ++ns;
          }
        caster.occluded(ns, so.data(), sdir.data(), 0.0f, 1e4f, occ.data());
      }
      auto t1 = Clock::now();
      cast_t[row] = std::chrono::duration<double>(t1 - t0).count();
      std::vector<uint8_t> shadow(n, 0);
      for (size_t s = 0; s < ns; ++s) shadow[sidx[s]] = occ[s];
      auto shade = [&](const Hit& hh, const Eigen::Vector3f& oo, const Eigen::Vector3f& dd,
                       bool in_shadow) -> Eigen::Vector3f {
        if (!hh.hit()) {
          const float up = std::clamp(dd.z(), -1.0f, 1.0f);
          return scene.sky_rgb * (0.8f + 0.3f * up);
        }
        const Eigen::Vector3f p = oo + dd * hh.t;
        const uint32_t sd =
            hh.object >= 0 && size_t(hh.object) < scene.objects.size() ? scene.objects[hh.object].appearance_seed : 0;
        const Eigen::Vector3f a = albedo(static_cast<Material>(hh.material), sd, p, hh.normal);
        const float ndl = std::max(0.0f, hh.normal.dot(L));
        // Ambient falls off a little for surfaces facing down (cheap sky-light term).
        const float amb = scene.ambient * (0.75f + 0.25f * hh.normal.z());
        return a * (amb + (in_shadow ? 0.0f : scene.light_strength * ndl));
      };
      size_t gi = 0;
      for (size_t k = 0; k < n; ++k) {
        Eigen::Vector3f c = shade(h[k], o[k], d[k], shadow[k] != 0);
        if (gi < behind.size() && behind[gi].first == k) {
          const Hit& hb = behind[gi].second;
          c = 0.35f * c + 0.65f * shade(hb, o[k], d[k], false);
          ++gi;
        }
        const int i = pix[k];
        const int u = i % W, v = i / W;
        const float du = u - float(cam.cx), dv = v - float(cam.cy);
        const float vig = 1.0f - float(P.vignetting) * (du * du + dv * dv) / diag2;
        c *= float(P.exposure) * vig;
        const uint64_t hs = mix(seed ^ (uint64_t(i) * 0x9E3779B97F4A7C15ull));
        cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
        for (int ch = 0; ch < 3; ++ch) {
          const float nz = P.noise_sigma > 0 ? float(P.noise_sigma) * gauss(mix(hs + ch)) : 0.0f;
          const int val = int(to_srgb8(c[ch])) + int(std::lround(nz));
          px[2 - ch] = static_cast<uint8_t>(std::clamp(val, 0, 255));  // BGR
        }
        if (hits_out) (*hits_out)[i] = PixelHit{h[k].t, h[k].class_id, h[k].object};
        if (self_mask && h[k].body) self_mask->at<uint8_t>(v, u) = 1;
      }
      shade_t[row] = since(t1);
    }
  });
  if (stats) {
    for (int r = 0; r < ty; ++r) {
      stats->cast_s += cast_t[r];
      stats->shade_s += shade_t[r];
    }
    stats->rays += size_t(W) * H;
  }
  return img;
}

LidarBeams cast_lidar_beams(const RayCaster& caster, const LidarSensor& lidar,
                            const std::function<Transform(double)>& pose_at, const LidarSimParams& P, uint64_t seed,
                            RenderStats* stats) {
  const int A = lidar.num_azimuths();
  const int B = static_cast<int>(lidar.elevations_deg.size());
  LidarBeams lb;
  lb.rings = B;
  const double period = 1.0 / lidar.rate_hz;
  std::vector<float> ce(B), se(B);
  for (int r = 0; r < B; ++r) {
    ce[r] = float(std::cos(lidar.elevations_deg[r] * kPi / 180));
    se[r] = float(std::sin(lidar.elevations_deg[r] * kPi / 180));
  }
  // Column poses first (sequential: pose_at may not be thread-safe), then rays in parallel.
  std::vector<Transform> poses(A);
  std::vector<double>& times = lb.column_time_s;
  times.resize(A);
  for (int j = 0; j < A; ++j) {
    times[j] = (j + 0.5) / A * period - 0.5 * period;
    poses[j] = pose_at(times[j]);
  }
  const size_t N = size_t(A) * B;
  std::vector<Eigen::Vector3f>&o = lb.origin, &d = lb.dir, &dl = lb.dir_lidar;
  std::vector<float> ray_time(N);  // the column's capture time, where the body meets the beam
  o.resize(N);
  d.resize(N);
  dl.resize(N);
  for (int j = 0; j < A; ++j) {
    const double az = -kPi + j * (2 * kPi / A);
    const float ca = float(std::cos(az)), sa = float(std::sin(az));
    const Eigen::Matrix3f R = poses[j].linear().cast<float>();
    const Eigen::Vector3f t = poses[j].translation().cast<float>();
    for (int r = 0; r < B; ++r) {
      const size_t i = size_t(j) * B + r;
      dl[i] = Eigen::Vector3f(ce[r] * ca, ce[r] * sa, se[r]);
      o[i] = t;
      d[i] = R * dl[i];
      ray_time[i] = float(times[j]);
    }
  }
  auto t0 = Clock::now();
  std::vector<Hit>& hits = lb.hit;
  hits.resize(N);
  parallel_for(N, 0, 4096, [&](size_t b, size_t e) {
    caster.intersect(e - b, o.data() + b, d.data() + b, 0.0f, float(lidar.max_range_m) + 1.0f, hits.data() + b, false,
                     ray_time.data() + b);
  });
  // Glass mostly transmits: at the front face of a pane the ray returns with glass_return_prob,
  // else it continues (through the pane's back face without a second draw); up to 3 panes.
  for (size_t i = 0; i < N; ++i) {
    int32_t passed = -1;
    for (int layer = 0; layer < 8 && hits[i].hit() && hits[i].material == static_cast<uint8_t>(Material::kGlass);
         ++layer) {
      const bool same_pane = hits[i].object == passed;
      if (!same_pane && (layer >= 6 || hash_uniform(seed ^ 0x61A55ull, i * 8 + layer) < P.glass_return_prob)) break;
      passed = hits[i].object;
      Hit nb;
      caster.intersect1(o[i], d[i], hits[i].t + 1e-4f, float(lidar.max_range_m) + 1.0f, &nb, ray_time[i]);
      hits[i] = nb;
    }
  }
  if (stats) {
    stats->cast_s += since(t0);
    stats->rays += N;
  }
  return lb;
}

LidarSweep simulate_lidar(const RayCaster& caster, const Scene& scene, const LidarSensor& lidar,
                          const std::function<Transform(double)>& pose_at, const LidarSimParams& P, uint64_t seed,
                          RenderStats* stats) {
  const LidarBeams lb = cast_lidar_beams(caster, lidar, pose_at, P, seed, stats);
  const int B = lb.rings;
  const size_t N = lb.hit.size();
  const std::vector<Hit>& hits = lb.hit;
  const std::vector<Eigen::Vector3f>& d = lb.dir;
  const std::vector<Eigen::Vector3f>& dl = lb.dir_lidar;
  const std::vector<double>& times = lb.column_time_s;
  auto t1 = Clock::now();
  LidarSweep s;
  s.reserve(N / 2);
  for (size_t i = 0; i < N; ++i) {
    const Hit& h = hits[i];
    if (!h.hit()) continue;
    const uint64_t hs = mix(seed ^ (i * 0xD1B54A32D192ED03ull));
    const double range = h.t + lidar.range_noise_m * gauss(hs);
    if (range < lidar.min_range_m || range > lidar.max_range_m) continue;
    const float refl = material_reflectivity(static_cast<Material>(h.material));
    double pdrop = P.dropout_prob;
    if (refl < 0.1f) pdrop += P.dark_dropout * range / lidar.max_range_m;
    if (u01(mix(hs ^ 0xD0)) < pdrop) continue;
    const float cosi = std::abs(h.normal.dot(d[i]));
    float inten = refl * (0.3f + 0.7f * cosi) + float(P.intensity_noise) * gauss(mix(hs ^ 0x1E));
    inten = std::clamp(inten, 0.0f, 1.0f);
    const int j = static_cast<int>(i / B), r = static_cast<int>(i % B);
    const SceneObject* ob =
        h.object >= 0 && size_t(h.object) < scene.objects.size() ? &scene.objects[h.object] : nullptr;
    const int32_t inst = ob && ob->dynamic ? ob->instance_id : 0;
    s.push_back(dl[i] * float(range), inten, static_cast<uint16_t>(r), float(times[j]), h.class_id, inst);
  }
  if (stats) stats->shade_s += since(t1);
  return s;
}

}  // namespace hocc::sim
