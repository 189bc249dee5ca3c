// Embree 3 wrapper: two scenes (static, dynamic), primary / shadow masks, packets of 16.
#include "data/sim/raycaster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

namespace hocc::sim {

namespace {
constexpr unsigned kMaskPrimary = 1, kMaskShadow = 2;

void check(RTCDevice dev, const char* what) {
  const RTCError e = rtcGetDeviceError(dev);
  if (e != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("embree: ") + what + " failed (" + std::to_string(int(e)) + ")");
}
}  // namespace

struct RayCaster::Impl {
  RTCDevice dev = nullptr;
  RTCScene stat = nullptr, dyn = nullptr, body = nullptr, body_frame = nullptr;
  // Per geometry of the static scene: triangle index in the static mesh of each primitive.
  std::vector<std::vector<int32_t>> stat_map;
  std::vector<int32_t> dyn_map;
  ~Impl() {
    if (stat) rtcReleaseScene(stat);
    if (dyn) rtcReleaseScene(dyn);
    if (body) rtcReleaseScene(body);
    if (body_frame) rtcReleaseScene(body_frame);
    if (dev) rtcReleaseDevice(dev);
  }
  /// Adds the triangles of `m` selected by `keep` as one geometry with `mask`; returns the map.
  static std::vector<int32_t> add(RTCDevice dev, RTCScene sc, unsigned id, const Mesh& m, unsigned mask,
                                  const std::function<bool(size_t)>& keep) {
    std::vector<int32_t> map;
    for (size_t i = 0; i < m.triangles.size(); ++i)
      if (keep(i)) map.push_back(static_cast<int32_t>(i));
    if (map.empty()) return map;  // an empty geometry is not attached; its id stays unused
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), std::max<size_t>(1, m.vertices.size())));
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
    if (m.vertices.empty()) v[0] = v[1] = v[2] = 0;
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), map.size()));
    for (size_t i = 0; i < map.size(); ++i)
      for (int k = 0; k < 3; ++k) idx[3 * i + k] = static_cast<unsigned>(m.triangles[map[i]][k]);
    rtcSetGeometryMask(g, mask);
    rtcCommitGeometry(g);
    rtcAttachGeometryByID(sc, g, id);
    rtcReleaseGeometry(g);
    return map;
  }
};

RayCaster::RayCaster() : impl_(std::make_unique<Impl>()) {
  impl_->dev = rtcNewDevice(nullptr);
  if (!impl_->dev) throw std::runtime_error("embree: cannot create a device");
  set_dynamic(Mesh());
}

RayCaster::~RayCaster() = default;

void RayCaster::set_static(const Mesh& mesh) {
  static_ = mesh;
  if (impl_->stat) rtcReleaseScene(impl_->stat);
  impl_->stat = rtcNewScene(impl_->dev);
  rtcSetSceneBuildQuality(impl_->stat, RTC_BUILD_QUALITY_HIGH);
  impl_->stat_map.clear();
  impl_->stat_map.push_back(Impl::add(impl_->dev, impl_->stat, 0, static_, kMaskPrimary | kMaskShadow,
                                      [&](size_t i) { return static_.casts_shadow[i] != 0; }));
  impl_->stat_map.push_back(Impl::add(impl_->dev, impl_->stat, 1, static_, kMaskPrimary,
                                      [&](size_t i) { return static_.casts_shadow[i] == 0; }));
  rtcCommitScene(impl_->stat);
  check(impl_->dev, "building the static scene");
}

void RayCaster::set_dynamic(const Mesh& mesh) {
  dynamic_ = mesh;
  if (impl_->dyn) rtcReleaseScene(impl_->dyn);
  impl_->dyn = rtcNewScene(impl_->dev);
  impl_->dyn_map =
      Impl::add(impl_->dev, impl_->dyn, 0, dynamic_, kMaskPrimary | kMaskShadow, [](size_t) { return true; });
  rtcCommitScene(impl_->dyn);
  check(impl_->dev, "building the dynamic scene");
  if (!impl_->stat) set_static(Mesh());
}

namespace {
/// A body scene of one triangle geometry with one vertex buffer per time step (motion blur when
/// more than one); low build quality: it is rebuilt every frame and has a few hundred triangles.
RTCScene body_scene(RTCDevice dev, const std::vector<const std::vector<Eigen::Vector3f>*>& steps,
                    const std::vector<Eigen::Vector3i>& triangles) {
  RTCScene sc = rtcNewScene(dev);
  rtcSetSceneBuildQuality(sc, RTC_BUILD_QUALITY_LOW);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_LOW);
  rtcSetGeometryTimeStepCount(g, static_cast<unsigned>(steps.size()));
  for (size_t k = 0; k < steps.size(); ++k) {
    const auto& vs = *steps[k];
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, static_cast<unsigned>(k),
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float), vs.size()));
    for (size_t i = 0; i < vs.size(); ++i)
      for (int c = 0; c < 3; ++c) v[3 * i + c] = vs[i][c];
  }
  auto* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  for (size_t i = 0; i < triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) idx[3 * i + c] = static_cast<unsigned>(triangles[i][c]);
  rtcSetGeometryMask(g, kMaskPrimary | kMaskShadow);
  rtcCommitGeometry(g);
  rtcAttachGeometryByID(sc, g, 0);
  rtcReleaseGeometry(g);
  rtcCommitScene(sc);
  return sc;
}
}  // namespace

void RayCaster::set_body(const std::vector<Mesh>& keys, double t0, double t1) {
  if (impl_->body) rtcReleaseScene(impl_->body);
  if (impl_->body_frame) rtcReleaseScene(impl_->body_frame);
  impl_->body = impl_->body_frame = nullptr;
  body_ = Mesh();
  if (keys.empty() || keys[0].triangles.empty()) return;
  for (const Mesh& k : keys)
    if (k.vertices.size() != keys[0].vertices.size() || k.triangles.size() != keys[0].triangles.size())
      throw std::invalid_argument("RayCaster::set_body: key frames differ in topology");
  if (keys.size() > 1 && !(t1 > t0)) throw std::invalid_argument("RayCaster::set_body: need t1 > t0");
  body_ = keys[0];
  body_t0_ = t0;
  body_t1_ = t1;
  auto bounds = [](const std::vector<Eigen::Vector3f>& vs, Eigen::Vector3f* lo, Eigen::Vector3f* hi) {
    for (const auto& v : vs) {
      *lo = lo->cwiseMin(v);
      *hi = hi->cwiseMax(v);
    }
  };
  const Eigen::Vector3f slack = Eigen::Vector3f::Constant(1e-3f);  // float slack for Embree's own tests
  body_lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  body_hi_ = -body_lo_;
  std::vector<const std::vector<Eigen::Vector3f>*> steps;
  for (const Mesh& k : keys) {
    bounds(k.vertices, &body_lo_, &body_hi_);
    steps.push_back(&k.vertices);
  }
  body_lo_ -= slack;
  body_hi_ += slack;
  impl_->body = body_scene(impl_->dev, steps, body_.triangles);
  // Rays at the frame time (cameras, shadows) see the body as Embree interpolates it there, from
  // a scene without motion blur: cheaper to traverse, and its bounds are tighter.
  const float u = body_time(0.0f) * float(keys.size() - 1);
  const size_t a = std::min(keys.size() - 1, size_t(std::floor(u)));
  const size_t b = std::min(keys.size() - 1, a + 1);
  const float w = u - float(a);
  std::vector<Eigen::Vector3f> at0(keys[a].vertices.size());
  for (size_t i = 0; i < at0.size(); ++i) at0[i] = (1 - w) * keys[a].vertices[i] + w * keys[b].vertices[i];
  body_frame_lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  body_frame_hi_ = -body_frame_lo_;
  bounds(at0, &body_frame_lo_, &body_frame_hi_);
  body_frame_lo_ -= slack;
  body_frame_hi_ += slack;
  impl_->body_frame = body_scene(impl_->dev, {&at0}, body_.triangles);
  check(impl_->dev, "building the body scenes");
}

bool RayCaster::may_hit_body(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t0, float t1, bool frame) const {
  const Eigen::Vector3f& lo = frame ? body_frame_lo_ : body_lo_;
  const Eigen::Vector3f& hi = frame ? body_frame_hi_ : body_hi_;
  // z first: the body hangs below the head's sensors, so most rays that miss it leave upwards or
  // level and are out after one axis (this test runs for every camera and shadow ray).
  for (int k : {2, 0, 1}) {
    if (std::abs(d[k]) < 1e-12f) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    const float inv = 1.0f / d[k];
    float a = (lo[k] - o[k]) * inv, b = (hi[k] - o[k]) * inv;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

float RayCaster::body_time(float t) const {
  if (!(body_t1_ > body_t0_)) return 0.0f;
  return std::clamp(float((t - body_t0_) / (body_t1_ - body_t0_)), 0.0f, 1.0f);
}

void RayCaster::fill(Hit* h, unsigned geom, unsigned prim, float t, const Eigen::Vector3f& ng,
                     const Eigen::Vector3f& dir, Source src) const {
  const bool dyn = src == Source::kDynamic;
  const int32_t tri = src == Source::kBody ? int32_t(prim) : dyn ? impl_->dyn_map[prim] : impl_->stat_map[geom][prim];
  const Mesh& m = src == Source::kBody ? body_ : dyn ? dynamic_ : static_;
  h->t = t;
  Eigen::Vector3f n = ng.normalized();
  if (n.dot(dir) > 0) n = -n;
  h->normal = n;
  h->triangle = tri;
  h->dynamic = dyn;
  h->class_id = m.class_id[tri];
  h->material = m.material[tri];
  h->object = m.object[tri];
  h->body = src == Source::kBody;
}

void RayCaster::intersect(size_t n, const Eigen::Vector3f* o, const Eigen::Vector3f* d, float tnear, float tfar,
                          Hit* hits, bool coherent, const float* times) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16], body_valid[16];
  unsigned stat_geom[16], stat_prim[16], dyn_geom[16], dyn_prim[16];
  float stat_ng[16][3], dyn_ng[16][3];
  const bool body = impl_->body != nullptr;
  const float t_frame = body ? body_time(0.0f) : 0.0f;
  for (size_t b = 0; b < n; b += 16) {
    const size_t m = std::min<size_t>(16, n - b);
    for (size_t k = 0; k < 16; ++k) {
      valid[k] = k < m ? -1 : 0;
      const size_t i = b + std::min(k, m - 1);
      rh.ray.org_x[k] = o[i].x();
      rh.ray.org_y[k] = o[i].y();
      rh.ray.org_z[k] = o[i].z();
      rh.ray.dir_x[k] = d[i].x();
      rh.ray.dir_y[k] = d[i].y();
      rh.ray.dir_z[k] = d[i].z();
      rh.ray.tnear[k] = tnear;
      rh.ray.tfar[k] = tfar;
      rh.ray.time[k] = body && times ? body_time(times[i]) : t_frame;
      rh.ray.mask[k] = kMaskPrimary;
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->stat, &ctx, &rh);
    for (size_t k = 0; k < 16; ++k) {
      stat_geom[k] = rh.hit.geomID[k];
      stat_prim[k] = rh.hit.primID[k];
      stat_ng[k][0] = rh.hit.Ng_x[k];
      stat_ng[k][1] = rh.hit.Ng_y[k];
      stat_ng[k][2] = rh.hit.Ng_z[k];
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
    // The dynamic scene only needs to beat the static hit (tfar was shortened by the first call).
    if (!dynamic_.triangles.empty()) rtcIntersect16(valid, impl_->dyn, &ctx, &rh);
    int any_body = 0;
    if (body)
      for (size_t k = 0; k < m; ++k) {
        const Eigen::Vector3f ok(rh.ray.org_x[k], rh.ray.org_y[k], rh.ray.org_z[k]);
        const Eigen::Vector3f dk(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
        body_valid[k] = may_hit_body(ok, dk, tnear, rh.ray.tfar[k], !times) ? -1 : 0;
        any_body |= body_valid[k];
      }
    if (any_body) {  // the body likewise only needs to beat the nearer of the two
      for (size_t k = m; k < 16; ++k) body_valid[k] = 0;
      for (size_t k = 0; k < 16; ++k) {
        dyn_geom[k] = rh.hit.geomID[k];
        dyn_prim[k] = rh.hit.primID[k];
        dyn_ng[k][0] = rh.hit.Ng_x[k];
        dyn_ng[k][1] = rh.hit.Ng_y[k];
        dyn_ng[k][2] = rh.hit.Ng_z[k];
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(body_valid, times ? impl_->body : impl_->body_frame, &ctx, &rh);
    }
    for (size_t k = 0; k < m; ++k) {
      Hit& h = hits[b + k];
      const Eigen::Vector3f dir(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
      const unsigned dg = any_body ? dyn_geom[k] : rh.hit.geomID[k];
      if (any_body && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
        fill(&h, 0, rh.hit.primID[k], rh.ray.tfar[k], Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]),
             dir, Source::kBody);
      else if (dg != RTC_INVALID_GEOMETRY_ID && any_body)
        fill(&h, dg, dyn_prim[k], rh.ray.tfar[k], Eigen::Vector3f(dyn_ng[k][0], dyn_ng[k][1], dyn_ng[k][2]), dir,
             Source::kDynamic);
      else if (dg != RTC_INVALID_GEOMETRY_ID)
        fill(&h, dg, rh.hit.primID[k], rh.ray.tfar[k], Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]),
             dir, Source::kDynamic);
      else if (stat_geom[k] != RTC_INVALID_GEOMETRY_ID)
        fill(&h, stat_geom[k], stat_prim[k], rh.ray.tfar[k],
             Eigen::Vector3f(stat_ng[k][0], stat_ng[k][1], stat_ng[k][2]), dir, Source::kStatic);
      else h = Hit{-1.0f};
    }
  }
}

void RayCaster::intersect1(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar, Hit* hit,
                           float time_s) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = tnear;
  rh.ray.tfar = tfar;
  rh.ray.time = impl_->body ? body_time(time_s) : 0.0f;
  rh.ray.mask = kMaskPrimary;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->stat, &ctx, &rh);
  const unsigned sg = rh.hit.geomID, sp = rh.hit.primID;
  const Eigen::Vector3f sn(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  if (!dynamic_.triangles.empty()) rtcIntersect1(impl_->dyn, &ctx, &rh);
  const unsigned dg = rh.hit.geomID, dp = rh.hit.primID;
  const Eigen::Vector3f dn(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  const bool frame = time_s == 0.0f;
  if (impl_->body && may_hit_body(o, d, tnear, rh.ray.tfar, frame))
    rtcIntersect1(frame ? impl_->body_frame : impl_->body, &ctx, &rh);
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
    fill(hit, 0, rh.hit.primID, rh.ray.tfar, Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), d, Source::kBody);
  else if (dg != RTC_INVALID_GEOMETRY_ID) fill(hit, dg, dp, rh.ray.tfar, dn, d, Source::kDynamic);
  else if (sg != RTC_INVALID_GEOMETRY_ID) fill(hit, sg, sp, rh.ray.tfar, sn, d, Source::kStatic);
  else *hit = Hit{-1.0f};
}

void RayCaster::occluded(size_t n, const Eigen::Vector3f* o, const Eigen::Vector3f* d, float tnear, float tfar,
                         uint8_t* out) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(64) RTCRay16 r;
  alignas(64) int valid[16];
  const float t_frame = impl_->body ? body_time(0.0f) : 0.0f;
  for (size_t b = 0; b < n; b += 16) {
    const size_t m = std::min<size_t>(16, n - b);
    for (size_t k = 0; k < 16; ++k) {
      valid[k] = k < m ? -1 : 0;
      const size_t i = b + std::min(k, m - 1);
      r.org_x[k] = o[i].x();
      r.org_y[k] = o[i].y();
      r.org_z[k] = o[i].z();
      r.dir_x[k] = d[i].x();
      r.dir_y[k] = d[i].y();
      r.dir_z[k] = d[i].z();
      r.tnear[k] = tnear;
      r.tfar[k] = tfar;
      r.time[k] = t_frame;
      r.mask[k] = kMaskShadow;
      r.id[k] = static_cast<unsigned>(k);
      r.flags[k] = 0;
    }
    rtcOccluded16(valid, impl_->stat, &ctx, &r);
    // An occluded ray has tfar = -inf; test the dynamic scene with the rest.
    for (size_t k = 0; k < m; ++k)
      if (r.tfar[k] < 0) valid[k] = 0;
    if (!dynamic_.triangles.empty()) rtcOccluded16(valid, impl_->dyn, &ctx, &r);
    if (impl_->body) {
      int any = 0;
      for (size_t k = 0; k < m; ++k) {
        if (r.tfar[k] < 0 || !may_hit_body(o[b + k], d[b + k], tnear, tfar, true)) valid[k] = 0;
        any |= valid[k];
      }
      if (any) rtcOccluded16(valid, impl_->body_frame, &ctx, &r);
    }
    for (size_t k = 0; k < m; ++k) out[b + k] = r.tfar[k] < 0 ? 1 : 0;
  }
}

}  // namespace hocc::sim
