// Rig coverage: lines of sight from every camera to every voxel and floor cell, one LiDAR sweep,
// through the world and the body, cast with the simulator's Embree ray caster.
#include "data/rig/coverage.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/config.h"
#include "core/error.h"
#include "core/names.h"
#include "core/parallel.h"
#include "data/annotate/visibility.h"
#include "data/sim/raycaster.h"
#include "data/sim/sensors.h"
#include "data/sim/simulator.h"

namespace hocc::rig {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kFloorTol = 0.02;  // a floor point or return within 2 cm of the floor's height
constexpr size_t kChunk = 4096;     // rays per Embree call

/// A surface met along a line of sight; a hit on the floor plane counts as the floor.
bool on_floor(const sim::Hit& h, const Eigen::Vector3f& p, double floor_z) {
  return !h.body && h.normal.z() > 0.9f && std::abs(p.z() - floor_z) < kFloorTol;
}

/// Casts the rays o -> targets[i]; seen[i] = 1 when no surface (world or body) lies nearer than
/// |targets[i] - o| - tol.
void lines_of_sight(const sim::RayCaster& caster, const Eigen::Vector3f& o, const std::vector<Eigen::Vector3f>& targets,
                    float tol, int threads, std::vector<uint8_t>* seen) {
  const size_t n = targets.size();
  seen->assign(n, 0);
  parallel_for(n, threads, kChunk, [&](size_t b, size_t e) {
    std::vector<Eigen::Vector3f> origins(e - b, o), dirs(e - b);
    std::vector<float> dist(e - b);
    std::vector<sim::Hit> hits(e - b);
    float far = 0;
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f d = targets[i] - o;
      dist[i - b] = d.norm();
      dirs[i - b] = dist[i - b] > 1e-6f ? Eigen::Vector3f(d / dist[i - b]) : Eigen::Vector3f::UnitX();
      far = std::max(far, dist[i - b]);
    }
    caster.intersect(e - b, origins.data(), dirs.data(), 1e-3f, far + 1.0f, hits.data(), false);
    for (size_t i = b; i < e; ++i) (*seen)[i] = !hits[i - b].hit() || hits[i - b].t >= dist[i - b] - tol ? 1 : 0;
  });
}

/// Per camera, the voxels whose centres project into its image (pose-independent).
std::vector<std::vector<uint32_t>> voxels_in_view(const Rig& rig, const GridSpec& g, int threads) {
  const size_t nv = g.num_voxels();
  const size_t nc = rig.cameras.size();
  std::vector<uint32_t> bits(nv, 0);
  std::vector<Transform> T_cam_from_ego;
  for (const auto& c : rig.cameras) T_cam_from_ego.push_back(c.T_ego_from_cam.inverse());
  parallel_for(size_t(g.dims.x()), threads, 1, [&](size_t b, size_t e) {
    Eigen::Vector2d uv;
    for (size_t i = b; i < e; ++i)
      for (int j = 0; j < g.dims.y(); ++j)
        for (int k = 0; k < g.dims.z(); ++k) {
          const Eigen::Vector3d p = g.center(int(i), j, k);
          uint32_t m = 0;
          for (size_t c = 0; c < nc; ++c)
            if (rig.cameras[c].model.project(T_cam_from_ego[c] * p, &uv, true)) m |= 1u << c;
          bits[g.flat(int(i), j, k)] = m;
        }
  });
  std::vector<std::vector<uint32_t>> out(nc);
  for (size_t v = 0; v < nv; ++v)
    for (size_t c = 0; c < nc; ++c)
      if (bits[v] >> c & 1u) out[c].push_back(uint32_t(v));
  return out;
}

/// Centre of floor cell (r, c) of the map (PoseCoverage's layout), ego frame.
Eigen::Vector3d cell_center(int r, int c, double half, double cell, double floor_z) {
  return {half - (r + 0.5) * cell, half - (c + 0.5) * cell, floor_z};
}

double share(size_t count, size_t total) { return total ? double(count) / double(total) : 0.0; }

struct Measurer {
  const Rig& rig;
  const CoverageWorld& world;
  const CoverageOptions& opt;
  const std::vector<std::vector<uint32_t>>& in_view;
  int cells = 0;

  PoseCoverage measure(const BodyPose& pose, const PoseCoverage* none) const {
    const auto t0 = Clock::now();
    const GridSpec& g = opt.grid;
    const int threads = opt.threads;
    sim::RayCaster caster;
    caster.set_static(world.mesh);
    if (pose.body) caster.set_body({sim::ego_body_mesh(*pose.body, pose.arm_swing)}, 0, 0);
    PoseCoverage pc;
    pc.pose = pose.name;
    const size_t nv = g.num_voxels();
    pc.voxel_cameras.assign(nv, 0);
    pc.voxel_lidar.assign(nv, 0);
    pc.map_cells = cells;
    const size_t ncell = size_t(cells) * cells;
    pc.floor_camera_bits.assign(ncell, 0);
    pc.floor_lidar.assign(ncell, 0);
    pc.floor_body.assign(ncell, 0);
    std::vector<Eigen::Vector3f> floor_pts(ncell);
    for (int r = 0; r < cells; ++r)
      for (int c = 0; c < cells; ++c)
        floor_pts[size_t(r) * cells + c] = cell_center(r, c, opt.map_half_m, g.voxel_m, world.floor_z_m).cast<float>();
    const float voxel_tol = float(0.5 * std::sqrt(3.0) * g.voxel_m);

    // Cameras: voxels, floor cells, pixels.
    for (size_t ci = 0; ci < rig.cameras.size(); ++ci) {
      const CameraSensor& cam = rig.cameras[ci];
      const Eigen::Vector3f o = cam.T_ego_from_cam.translation().cast<float>();
      CameraCoverage cc;
      cc.name = cam.name;
      std::vector<Eigen::Vector3f> targets;
      targets.reserve(in_view[ci].size());
      for (uint32_t v : in_view[ci]) {
        const int k = int(v % g.dims.z()), j = int(v / g.dims.z() % g.dims.y()), i = int(v / g.dims.z() / g.dims.y());
        targets.push_back(g.center(i, j, k).cast<float>());
      }
      std::vector<uint8_t> seen;
      lines_of_sight(caster, o, targets, voxel_tol, threads, &seen);
      size_t nseen = 0;
      for (size_t t = 0; t < seen.size(); ++t)
        if (seen[t]) ++pc.voxel_cameras[in_view[ci][t]], ++nseen;
      cc.grid = share(nseen, nv);
      // Floor cells in view, then their lines of sight.
      const Transform T_cam_from_ego = cam.T_ego_from_cam.inverse();
      std::vector<Eigen::Vector3f> ftargets;
      std::vector<size_t> fidx;
      Eigen::Vector2d uv;
      for (size_t q = 0; q < ncell; ++q)
        if (cam.model.project(T_cam_from_ego * floor_pts[q].cast<double>(), &uv, true)) {
          ftargets.push_back(floor_pts[q]);
          fidx.push_back(q);
        }
      lines_of_sight(caster, o, ftargets, float(kFloorTol), threads, &seen);
      for (size_t t = 0; t < seen.size(); ++t)
        if (seen[t]) pc.floor_camera_bits[fidx[t]] |= 1u << ci;
      measure_pixels(caster, cam, &cc);
      pc.cameras.push_back(cc);
    }
    measure_lidar(caster, &pc);
    // The body's footprint: cells whose vertical line from the head's height meets the body first.
    if (pose.body) {
      std::vector<Eigen::Vector3f> tops(ncell);
      for (size_t q = 0; q < ncell; ++q) tops[q] = {floor_pts[q].x(), floor_pts[q].y(), 0.0f};
      std::vector<Eigen::Vector3f> down(ncell, Eigen::Vector3f(0, 0, -1));
      std::vector<sim::Hit> hits(ncell);
      caster.intersect(ncell, tops.data(), down.data(), 0.0f, float(-world.floor_z_m) + 1.0f, hits.data(), false);
      for (size_t q = 0; q < ncell; ++q) pc.floor_body[q] = hits[q].hit() && hits[q].body ? 1 : 0;
    }
    summarize(none, &pc);
    pc.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return pc;
  }

  /// Per-pixel figures on the camera scaled to opt.pixel_width: body pixels, nearest floor point.
  void measure_pixels(const sim::RayCaster& caster, const CameraSensor& cam, CameraCoverage* cc) const {
    const double s = std::min(1.0, double(opt.pixel_width) / cam.model.width);
    const CameraModel m = s < 1.0 ? cam.model.scaled(s) : cam.model;
    const RayTable table = RayTable::build(m);
    const Eigen::Matrix3f R = cam.T_ego_from_cam.linear().cast<float>();
    const Eigen::Vector3f o = cam.T_ego_from_cam.translation().cast<float>();
    std::vector<Eigen::Vector3f> dirs;
    for (size_t p = 0; p < table.rays.size(); ++p)
      if (table.valid[p]) dirs.push_back(R * table.rays[p]);
    std::vector<Eigen::Vector3f> origins(dirs.size(), o);
    std::vector<sim::Hit> hits(dirs.size());
    parallel_for(dirs.size(), opt.threads, kChunk, [&](size_t b, size_t e) {
      caster.intersect(e - b, origins.data() + b, dirs.data() + b, 1e-3f, 1000.0f, hits.data() + b, false);
    });
    size_t body = 0;
    double nearest = INFINITY;
    for (size_t p = 0; p < dirs.size(); ++p) {
      if (!hits[p].hit()) continue;
      if (hits[p].body) ++body;
      const Eigen::Vector3f x = o + hits[p].t * dirs[p];
      if (on_floor(hits[p], x, world.floor_z_m)) nearest = std::min(nearest, double(x.head<2>().norm()));
    }
    cc->body_pixels = share(body, dirs.size());
    if (std::isfinite(nearest)) cc->floor_min_m = nearest;
  }

  /// One sweep from a still robot: the voxels its beams cross, its floor returns, beams on the body.
  void measure_lidar(const sim::RayCaster& caster, PoseCoverage* pc) const {
    const GridSpec& g = opt.grid;
    const LidarSensor& L = rig.lidar;
    const sim::LidarBeams beams = sim::cast_lidar_beams(
        caster, L, [&](double) { return L.T_ego_from_lidar; }, sim::LidarSimParams{}, 0);
    size_t on_body = 0;
    double nearest = INFINITY;
    for (size_t i = 0; i < beams.hit.size(); ++i) {
      const sim::Hit& h = beams.hit[i];
      const Eigen::Vector3d o = beams.origin[i].cast<double>(), d = beams.dir[i].cast<double>();
      const bool ret = h.hit() && h.t >= L.min_range_m && h.t <= L.max_range_m;
      if (h.hit() && h.body && h.t <= L.max_range_m) ++on_body;
      if (h.hit() && h.body) continue;  // the body hides what lies behind it
      if (h.hit() && h.t < L.min_range_m) continue;
      // A beam that returns nothing in range crosses free space up to its range.
      const double t_end = ret ? h.t : L.max_range_m;
      annotate::traverse(g, o + L.min_range_m * d, d, t_end - L.min_range_m, [&](size_t v) {
        pc->voxel_lidar[v] = 1;
        return true;
      });
      if (!ret) continue;
      const Eigen::Vector3f x = beams.origin[i] + h.t * beams.dir[i];
      if (!on_floor(h, x, world.floor_z_m)) continue;
      nearest = std::min(nearest, double(x.head<2>().norm()));
      const int r = int(std::floor((opt.map_half_m - x.x()) / g.voxel_m));
      const int c = int(std::floor((opt.map_half_m - x.y()) / g.voxel_m));
      if (r >= 0 && c >= 0 && r < cells && c < cells) pc->floor_lidar[size_t(r) * cells + c] = 1;
    }
    pc->lidar_beams_on_body = share(on_body, beams.hit.size());
    if (std::isfinite(nearest)) pc->lidar_floor_min_m = nearest;
  }

  void summarize(const PoseCoverage* none, PoseCoverage* pc) const {
    const size_t nv = pc->voxel_cameras.size();
    size_t c1 = 0, c2 = 0, l = 0, both = 0, lost_c = 0, lost_l = 0;
    for (size_t v = 0; v < nv; ++v) {
      const bool cam = pc->voxel_cameras[v] > 0, lid = pc->voxel_lidar[v] > 0;
      c1 += cam;
      c2 += pc->voxel_cameras[v] > 1;
      l += lid;
      both += cam && lid;
      if (none) {
        lost_c += none->voxel_cameras[v] > 0 && !cam;
        lost_l += none->voxel_lidar[v] > 0 && !lid;
      }
    }
    pc->grid_camera = share(c1, nv);
    pc->grid_camera2 = share(c2, nv);
    pc->grid_lidar = share(l, nv);
    pc->grid_both = share(both, nv);
    pc->grid_lost_camera = share(lost_c, nv);
    pc->grid_lost_lidar = share(lost_l, nv);
    const double cell = opt.grid.voxel_m;
    const double rmax = *std::max_element(opt.floor_radii_m.begin(), opt.floor_radii_m.end());
    std::vector<size_t> cam_cells(rig.cameras.size(), 0);
    size_t in_rmax = 0;
    for (double radius : opt.floor_radii_m) {
      FloorDisc d;
      d.radius_m = radius;
      size_t n = 0, cam = 0, lid = 0, bo = 0, ei = 0, lost = 0;
      for (int r = 0; r < cells; ++r)
        for (int c = 0; c < cells; ++c) {
          const Eigen::Vector3d p = cell_center(r, c, opt.map_half_m, cell, 0);
          if (p.head<2>().norm() > radius) continue;
          const size_t q = size_t(r) * cells + c;
          const bool sc = pc->floor_camera_bits[q] != 0, sl = pc->floor_lidar[q] != 0;
          ++n;
          cam += sc;
          lid += sl;
          bo += sc && sl;
          ei += sc || sl;
          lost += none && none->floor_camera_bits[q] != 0 && !sc;
          if (radius == rmax) {
            ++in_rmax;
            for (size_t k = 0; k < cam_cells.size(); ++k) cam_cells[k] += pc->floor_camera_bits[q] >> k & 1u;
          }
        }
      d.camera = share(cam, n);
      d.lidar = share(lid, n);
      d.both = share(bo, n);
      d.either = share(ei, n);
      d.lost_camera = share(lost, n);
      pc->floor.push_back(d);
    }
    double nearest = INFINITY;
    for (size_t k = 0; k < pc->cameras.size(); ++k) {
      pc->cameras[k].floor = share(cam_cells[k], in_rmax);
      if (std::isfinite(pc->cameras[k].floor_min_m)) nearest = std::min(nearest, pc->cameras[k].floor_min_m);
    }
    if (std::isfinite(nearest)) pc->camera_floor_min_m = nearest;
  }
};

double azimuth_deg(const CameraSensor& c) {
  const Eigen::Vector3d z = c.T_ego_from_cam.linear().col(2);  // the optical axis in the ego frame
  return std::atan2(z.y(), z.x()) * 180 / kPi;
}

/// Whether camera `c` images the direction `d_ego` (at infinity).
bool images(const CameraSensor& c, const Eigen::Vector3d& d_ego) {
  Eigen::Vector2d uv;
  return c.model.project(c.T_ego_from_cam.linear().transpose() * d_ego, &uv, true);
}

}  // namespace

CoverageWorld CoverageWorld::flat_floor(double head_height_m) {
  if (!(head_height_m > 0.2 && head_height_m < 5.0))
    throw InputError("head_height_m: expected a height in (0.2, 5) m, got " + std::to_string(head_height_m));
  CoverageWorld w;
  w.name = "flat floor";
  w.floor_z_m = -head_height_m;
  sim::Attr floor;
  floor.class_id = 1;
  sim::add_aabb(w.mesh, {-50, -50, w.floor_z_m - 0.05}, {50, 50, w.floor_z_m}, floor);
  return w;
}

CoverageWorld CoverageWorld::from_scene(const sim::DataConfig& config, int clip, int frame) {
  const ClassSet classes = ClassSet::load(config.classes_path);
  const sim::SimClip sc(config, classes, clip);
  if (frame < 0 || frame >= sc.num_frames())
    throw InputError(config.source + ": frame " + std::to_string(frame) + " out of range (" +
                     std::to_string(sc.num_frames()) + " frames)");
  const double t = sc.frame_time(frame);
  const Transform T_ego_from_scene = sc.T_scene_from_ego(t).inverse();
  CoverageWorld w;
  w.name = config.name + " " + config.clip_name(clip) + " frame " + std::to_string(frame);
  w.mesh.append(sc.scene().static_mesh, T_ego_from_scene);
  w.mesh.append(sc.scene().dynamic_mesh(t), T_ego_from_scene);
  w.floor_z_m = (T_ego_from_scene * Eigen::Vector3d::Zero()).z();  // the scene's floor is z = 0
  return w;
}

BodySpec BodySpec::load(const std::string& path) {
  const ConfigNode n = ConfigNode::load_file(path);
  BodySpec b;
  b.name = n.get<std::string>("name", b.name);
  b.head_height_m = n.get<double>("head_height_m", b.head_height_m);
  if (!(b.head_height_m > 0.2 && b.head_height_m < 5.0)) n.fail_key("head_height_m", "expected a height in (0.2, 5) m");
  if (n.has("shape")) b.shape = sim::EgoBodyParams::from_config(n.child("shape"));
  n.finish();
  return b;
}

std::vector<BodyPose> standard_poses(const sim::EgoBodyParams& shape) {
  sim::EgoBodyParams walk = shape, carry = shape, reach = shape;
  walk.enabled = carry.enabled = reach.enabled = true;
  walk.carry_box = walk.reach = false;
  carry.carry_box = true;
  carry.reach = false;
  reach.carry_box = false;
  reach.reach = true;
  return {{"none", std::nullopt, 0}, {"walk", walk, 1.0}, {"carry", carry, 0}, {"reach", reach, 0}};
}

std::vector<BodyPose> select_poses(const sim::EgoBodyParams& shape, const std::vector<std::string>& names) {
  const std::vector<BodyPose> all = standard_poses(shape);
  std::vector<std::string> known;
  for (const auto& p : all) known.push_back(p.name);
  std::vector<BodyPose> out;
  for (const auto& n : names) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const BodyPose& p) { return p.name == n; });
    if (it == all.end()) {
      const std::string near = closest_name(n, known);
      throw InputError("--poses: unknown pose '" + n + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                       "; expected none, walk, carry or reach");
    }
    out.push_back(*it);
  }
  return out;
}

RigCoverage measure_rig_coverage(const Rig& rig, const std::vector<BodyPose>& poses, const CoverageWorld& world,
                                 const CoverageOptions& opt) {
  if (rig.cameras.size() > 32) throw InputError(rig.name + ": more than 32 cameras");
  if (opt.floor_radii_m.empty()) throw InputError("floor radii: none given");
  for (double r : opt.floor_radii_m)
    if (!(r > 0 && r <= opt.map_half_m))
      throw InputError("floor radius " + std::to_string(r) + " m: expected (0, map half]");
  const auto in_view = voxels_in_view(rig, opt.grid, opt.threads);
  Measurer m{rig, world, opt, in_view, int(std::lround(2 * opt.map_half_m / opt.grid.voxel_m))};
  RigCoverage rc;
  rc.rig = rig.name;
  rc.world = world.name;
  const std::vector<BodyPose> std_poses = standard_poses(sim::EgoBodyParams{});
  rc.poses.push_back(m.measure(std_poses.front(), nullptr));  // "none": the reference of the lost shares
  for (const BodyPose& p : poses)
    if (p.body) rc.poses.push_back(m.measure(p, &rc.poses.front()));
  rc.overlaps = camera_overlaps(rig, opt.pixel_width);
  return rc;
}

std::vector<CameraOverlap> camera_overlaps(const Rig& rig, int pixel_width) {
  const size_t n = rig.cameras.size();
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return azimuth_deg(rig.cameras[a]) < azimuth_deg(rig.cameras[b]); });
  std::vector<CameraOverlap> out;
  if (n < 2) return out;
  const size_t pairs = n == 2 ? 1 : n;
  constexpr double kStepDeg = 0.05;
  for (size_t k = 0; k < pairs; ++k) {
    const CameraSensor& a = rig.cameras[order[k]];
    const CameraSensor& b = rig.cameras[order[(k + 1) % n]];
    CameraOverlap ov;
    ov.a = a.name;
    ov.b = b.name;
    int both = 0;
    for (int s = 0; s < int(360 / kStepDeg); ++s) {
      const double az = (s + 0.5) * kStepDeg * kPi / 180;
      const Eigen::Vector3d d(std::cos(az), std::sin(az), 0);
      both += images(a, d) && images(b, d);
    }
    ov.horizon_deg = both * kStepDeg;
    // Pixels of a (scaled to pixel_width) whose directions b images; a's centre row at native size.
    const double s = std::min(1.0, double(pixel_width) / a.model.width);
    const RayTable table = RayTable::build(s < 1.0 ? a.model.scaled(s) : a.model);
    size_t valid = 0, shared = 0;
    for (size_t p = 0; p < table.rays.size(); ++p) {
      if (!table.valid[p]) continue;
      ++valid;
      shared += images(b, a.T_ego_from_cam.linear() * table.rays[p].cast<double>());
    }
    ov.share_a = share(shared, valid);
    Eigen::Vector3d ray;
    for (int u = 0; u < a.model.width; ++u)
      if (a.model.unproject({double(u), 0.5 * (a.model.height - 1)}, &ray))
        ov.center_row_px += images(b, a.T_ego_from_cam.linear() * ray);
    out.push_back(ov);
  }
  return out;
}

}  // namespace hocc::rig
