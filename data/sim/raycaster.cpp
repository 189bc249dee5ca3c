// Embree 3 wrapper: two scenes (static, dynamic), primary / shadow masks, packets of 16.
#include "data/sim/raycaster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

namespace hocc::sim {

void parallel_for(size_t n, size_t grain, const std::function<void(size_t, size_t)>& f) {
  const size_t threads = std::max<size_t>(1, std::min<size_t>(std::thread::hardware_concurrency(), (n + grain - 1) / grain));
  if (threads <= 1) {
    if (n) f(0, n);
    return;
  }
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (;;) {
      const size_t b = next.fetch_add(grain);
      if (b >= n) return;
      f(b, std::min(n, b + grain));
    }
  };
  std::vector<std::thread> pool;
  for (size_t i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

namespace {
constexpr unsigned kMaskPrimary = 1, kMaskShadow = 2;

void check(RTCDevice dev, const char* what) {
  const RTCError e = rtcGetDeviceError(dev);
  if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("embree: ") + what + " failed (" + std::to_string(int(e)) + ")");
}
}  // namespace

struct RayCaster::Impl {
  RTCDevice dev = nullptr;
  RTCScene stat = nullptr, dyn = nullptr;
  // Per geometry of the static scene: triangle index in the static mesh of each primitive.
  std::vector<std::vector<int32_t>> stat_map;
  std::vector<int32_t> dyn_map;
  ~Impl() {
    if (stat) rtcReleaseScene(stat);
    if (dyn) rtcReleaseScene(dyn);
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
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          std::max<size_t>(1, m.vertices.size())));
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
    if (m.vertices.empty()) v[0] = v[1] = v[2] = 0;
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), map.size()));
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
  impl_->dyn_map = Impl::add(impl_->dev, impl_->dyn, 0, dynamic_, kMaskPrimary | kMaskShadow, [](size_t) { return true; });
  rtcCommitScene(impl_->dyn);
  check(impl_->dev, "building the dynamic scene");
  if (!impl_->stat) set_static(Mesh());
}

void RayCaster::fill(Hit* h, unsigned geom, unsigned prim, float t, const Eigen::Vector3f& ng, const Eigen::Vector3f& dir,
                     bool dyn) const {
  const int32_t tri = dyn ? impl_->dyn_map[prim] : impl_->stat_map[geom][prim];
  const Mesh& m = dyn ? dynamic_ : static_;
  h->t = t;
  Eigen::Vector3f n = ng.normalized();
  if (n.dot(dir) > 0) n = -n;
  h->normal = n;
  h->triangle = tri;
  h->dynamic = dyn;
  h->class_id = m.class_id[tri];
  h->material = m.material[tri];
  h->object = m.object[tri];
}

void RayCaster::intersect(size_t n, const Eigen::Vector3f* o, const Eigen::Vector3f* d, float tnear, float tfar, Hit* hits,
                          bool coherent) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  unsigned stat_geom[16], stat_prim[16];
  float stat_ng[16][3];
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
      rh.ray.time[k] = 0;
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
    for (size_t k = 0; k < m; ++k) {
      Hit& h = hits[b + k];
      const Eigen::Vector3f dir(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
      if (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
        fill(&h, rh.hit.geomID[k], rh.hit.primID[k], rh.ray.tfar[k], Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]), dir, true);
      else if (stat_geom[k] != RTC_INVALID_GEOMETRY_ID)
        fill(&h, stat_geom[k], stat_prim[k], rh.ray.tfar[k], Eigen::Vector3f(stat_ng[k][0], stat_ng[k][1], stat_ng[k][2]), dir, false);
      else
        h = Hit{-1.0f};
    }
  }
}

void RayCaster::intersect1(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tnear, float tfar, Hit* hit) const {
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
  rh.ray.time = 0;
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
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID)
    fill(hit, rh.hit.geomID, rh.hit.primID, rh.ray.tfar, Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), d, true);
  else if (sg != RTC_INVALID_GEOMETRY_ID)
    fill(hit, sg, sp, rh.ray.tfar, sn, d, false);
  else
    *hit = Hit{-1.0f};
}

void RayCaster::occluded(size_t n, const Eigen::Vector3f* o, const Eigen::Vector3f* d, float tnear, float tfar,
                         uint8_t* out) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(64) RTCRay16 r;
  alignas(64) int valid[16];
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
      r.time[k] = 0;
      r.mask[k] = kMaskShadow;
      r.id[k] = static_cast<unsigned>(k);
      r.flags[k] = 0;
    }
    rtcOccluded16(valid, impl_->stat, &ctx, &r);
    // An occluded ray has tfar = -inf; test the dynamic scene with the rest.
    for (size_t k = 0; k < m; ++k)
      if (r.tfar[k] < 0) valid[k] = 0;
    if (!dynamic_.triangles.empty()) rtcOccluded16(valid, impl_->dyn, &ctx, &r);
    for (size_t k = 0; k < m; ++k) out[b + k] = r.tfar[k] < 0 ? 1 : 0;
  }
}

}  // namespace hocc::sim
