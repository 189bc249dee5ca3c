#include "data/annotate/annotate.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <limits>
#include <memory>
#include <thread>

#include "core/error.h"
#include "core/parallel.h"
#include "data/annotate/visibility.h"
#include "data/annotate/voxelize.h"

namespace hocc::annotate {

PoseSource parse_pose_source(const std::string& s) {
  if (s == "gt") return PoseSource::kGroundTruth;
  if (s == "odometry") return PoseSource::kOdometry;
  throw InputError("--poses: '" + s + "' is not one of gt, odometry");
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kTimeStep_s = 2e-4;  // pose lattice within a sweep (see annotate.h)

struct ClipPoses {
  std::vector<double> ts;
  std::vector<Transform> world_from_ego;
  std::vector<Transform> ego_from_rig;
  // Interpolation frames a, b and weight s for time t (s from frame f's timestamp): the segment
  // towards the neighbour on t's side; constant beyond the clip's ends.
  void bracket(size_t f, double t, size_t* a, size_t* b, double* s) const {
    if (t < 0 && f > 0) {
      *a = f - 1;
      *b = f;
      *s = std::clamp(1.0 + t / (ts[f] - ts[f - 1]), 0.0, 1.0);
    } else if (t > 0 && f + 1 < ts.size()) {
      *a = f;
      *b = f + 1;
      *s = std::clamp(t / (ts[f + 1] - ts[f]), 0.0, 1.0);
    } else {
      *a = *b = f;
      *s = 0;
    }
  }
};

// The world xy tiles (1 m) that some frame's grid can reach, and the world z span of the grids:
// static points elsewhere can never be voxelized, so they are not accumulated (keeps memory
// bounded for long-range outdoor sweeps).
class Coverage {
 public:
  Coverage(const ClipPoses& P, const GridSpec& g) {
    const double margin = kTile + g.voxel_m;
    Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
    zlo_ = INFINITY;
    zhi_ = -INFINITY;
    std::vector<std::array<Eigen::Vector2d, 4>> corners;
    for (const auto& T : P.world_from_ego) {
      std::array<Eigen::Vector2d, 4> c;
      int k = 0;
      for (double x : {g.min_m.x(), g.max_m.x()})
        for (double y : {g.min_m.y(), g.max_m.y()}) {
          c[k] = (T * Eigen::Vector3d(x, y, 0)).head<2>();
          lo = lo.cwiseMin(c[k]);
          hi = hi.cwiseMax(c[k]);
          ++k;
        }
      corners.push_back(c);
      for (double z : {g.min_m.z(), g.max_m.z()})
        for (double x : {g.min_m.x(), g.max_m.x()})
          for (double y : {g.min_m.y(), g.max_m.y()}) {
            const double wz = (T * Eigen::Vector3d(x, y, z)).z();
            zlo_ = std::min(zlo_, wz - margin);
            zhi_ = std::max(zhi_, wz + margin);
          }
    }
    x0_ = std::floor(lo.x() / kTile) - 2;
    y0_ = std::floor(lo.y() / kTile) - 2;
    nx_ = int(std::ceil(hi.x() / kTile) - x0_) + 3;
    ny_ = int(std::ceil(hi.y() / kTile) - y0_) + 3;
    tiles_.assign(size_t(nx_) * ny_, 0);
    for (size_t f = 0; f < P.world_from_ego.size(); ++f) {
      const Transform inv = P.world_from_ego[f].inverse();
      Eigen::Vector2d flo = corners[f][0], fhi = corners[f][0];
      for (const auto& c : corners[f]) {
        flo = flo.cwiseMin(c);
        fhi = fhi.cwiseMax(c);
      }
      const int i0 = std::max(0, int(std::floor(flo.x() / kTile - x0_)) - 1);
      const int i1 = std::min(nx_ - 1, int(std::floor(fhi.x() / kTile - x0_)) + 1);
      const int j0 = std::max(0, int(std::floor(flo.y() / kTile - y0_)) - 1);
      const int j1 = std::min(ny_ - 1, int(std::floor(fhi.y() / kTile - y0_)) + 1);
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) {
          // Tile centre in this frame's ego frame, tested against the grid grown by a tile.
          const Eigen::Vector3d c((x0_ + i + 0.5) * kTile, (y0_ + j + 0.5) * kTile,
                                  P.world_from_ego[f].translation().z());
          const Eigen::Vector3d e = inv * c;
          if (e.x() >= g.min_m.x() - margin && e.x() <= g.max_m.x() + margin && e.y() >= g.min_m.y() - margin &&
              e.y() <= g.max_m.y() + margin)
            tiles_[size_t(i) * ny_ + j] = 1;
        }
    }
  }
  bool contains(const Eigen::Vector3d& p) const {
    if (!(p.z() >= zlo_ && p.z() <= zhi_)) return false;
    const double fi = std::floor(p.x() / kTile - x0_), fj = std::floor(p.y() / kTile - y0_);
    if (!(fi >= 0 && fj >= 0 && fi < nx_ && fj < ny_)) return false;
    return tiles_[size_t(fi) * ny_ + size_t(fj)] != 0;
  }

 private:
  static constexpr double kTile = 1.0;
  double x0_ = 0, y0_ = 0, zlo_ = 0, zhi_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<uint8_t> tiles_;
};

struct FramePrep {
  std::vector<Eigen::Vector3d> static_p;
  std::vector<uint8_t> static_slot;
  std::vector<int> dyn_id;
  std::vector<Eigen::Vector3d> dyn_p;
  std::vector<uint8_t> dyn_slot;
  std::vector<uint64_t> lidar_bits;
  uint64_t points = 0, out_of_range = 0, uncovered = 0, stray = 0, body = 0;
  std::vector<std::string> warnings;
};

std::vector<uint64_t> pack_bits(const std::vector<uint8_t>& m) {
  std::vector<uint64_t> b((m.size() + 63) / 64, 0);
  for (size_t i = 0; i < m.size(); ++i)
    if (m[i]) b[i >> 6] |= uint64_t(1) << (i & 63);
  return b;
}

// Runs produce(i) on `threads` workers, at most `window` frames ahead of consume(i, result),
// which runs on the calling thread in order 0, 1, 2 ... (so accumulation is deterministic).
template <class R, class Produce, class Consume>
void ordered_pipeline(size_t n, int threads, size_t window, Produce produce, Consume consume) {
  std::vector<std::optional<R>> ready(n);
  std::mutex m;
  std::condition_variable cv;
  size_t next = 0, consumed = 0;
  std::exception_ptr error;
  auto worker = [&]() {
    while (true) {
      size_t i;
      {
        std::unique_lock<std::mutex> lk(m);
        cv.wait(lk, [&] { return error || next >= n || next < consumed + window; });
        if (error || next >= n) return;
        i = next++;
      }
      try {
        R r = produce(i);
        std::lock_guard<std::mutex> lk(m);
        ready[i] = std::move(r);
      } catch (...) {
        std::lock_guard<std::mutex> lk(m);
        if (!error) error = std::current_exception();
      }
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  try {
    for (size_t i = 0; i < n; ++i) {
      R r;
      {
        std::unique_lock<std::mutex> lk(m);
        cv.wait(lk, [&] { return error || ready[i].has_value(); });
        if (error) break;
        r = std::move(*ready[i]);
        ready[i].reset();
      }
      consume(i, r);
      {
        std::lock_guard<std::mutex> lk(m);
        consumed = i + 1;
      }
      cv.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lk(m);
    if (!error) error = std::current_exception();
  }
  cv.notify_all();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// The instance id of every voxel (labels.npz `instances`, what RayPQ reads): a voxel whose voted
// label is the class of one of the frame's boxes gets that box's id when the box's object cells
// put points of that class into it; of several such boxes, the one with the most points (ties: the
// lower id). Every other voxel is 0. Static points never give an id: only boxed objects are
// instances, as in Occ3D's ground truth.
std::vector<int32_t> object_instances(const VoxelVoter& vv, const std::vector<uint8_t>& semantics,
                                      const std::vector<Box>& boxes, const std::map<int, CellCloud>& objects,
                                      const std::map<int, std::vector<Eigen::Vector3f>>& centroids) {
  std::vector<int32_t> inst(semantics.size(), 0);
  std::map<std::pair<int64_t, int>, uint64_t> points;  // (voxel, box id) -> points of the box's class
  for (const Box& b : boxes) {
    auto it = objects.find(b.id);
    if (it == objects.end() || b.class_id < 0 || b.class_id >= it->second.num_slots()) continue;
    const Eigen::Isometry3f ego_from_box = b.T_ego_from_box().cast<float>();
    const auto& cs = centroids.at(b.id);
    for (size_t i = 0; i < cs.size(); ++i) {
      const uint32_t c = it->second.counts(i)[b.class_id];
      const int64_t v = c ? vv.flat_of(ego_from_box * cs[i]) : -1;
      if (v >= 0 && semantics[size_t(v)] == b.class_id) points[{v, b.id}] += c;
    }
  }
  std::map<int64_t, uint64_t> best;      // voxel -> points of the box chosen so far
  for (const auto& [key, n] : points) {  // ascending (voxel, id): a later id must have more points
    auto [it, fresh] = best.emplace(key.first, n);
    if (fresh || n > it->second) {
      it->second = n;
      inst[size_t(key.first)] = key.second;
    }
  }
  return inst;
}

}  // namespace

void check_annotate_options(const AnnotateOptions& opt) {
  if (!(opt.cell_fraction > 0 && opt.cell_fraction <= 1))
    throw InputError("annotate: cell_fraction must be in (0, 1], got " + std::to_string(opt.cell_fraction));
  if (!(opt.box_margin_m >= 0 && opt.box_margin_m < 1)) throw InputError("annotate: box margin must be in [0, 1) m");
  if (opt.camera_stride < 1 || opt.camera_stride > 64) throw InputError("annotate: camera stride must be in 1..64");
  if (opt.threads < 0 || opt.threads > kMaxThreads)
    throw InputError("annotate: threads must be in 0.." + std::to_string(kMaxThreads));
  check_align_options(opt.align_options);
}

ClipReport annotate_clip(const Dataset& ds, const std::string& clip_name, const AnnotateOptions& opt,
                         const FrameCallback& on_frame, Progress* progress) {
  const ClipInfo& clip = ds.clip(clip_name);
  const GridSpec& grid = ds.grid();
  const ClassSet& classes = ds.classes();
  const Rig& rig = ds.rig();
  const size_t n = clip.frames.size();
  const int S = classes.num_ids() + 1;
  const int threads = resolve_threads(opt.threads);
  check_annotate_options(opt);

  ClipReport rep;
  rep.clip = clip_name;
  rep.frames = n;
  auto where = [&](size_t f) { return clip_name + "/" + clip.frames[f].id; };

  ClipPoses P;
  for (const auto& fi : clip.frames) {
    P.ts.push_back(fi.timestamp_s);
    const Transform& T = opt.poses == PoseSource::kOdometry ? fi.T_world_from_ego_odom : fi.T_world_from_ego;
    P.world_from_ego.push_back(T);
    P.ego_from_rig.push_back(fi.T_ego_from_rig);
  }
  for (size_t f = 0; f < n; ++f)
    if (!is_finite(P.world_from_ego[f]) || !is_finite(P.ego_from_rig[f]))
      throw InputError(where(f) + ": pose is missing or not finite");

  // Boxes of every frame (small), their world poses, and per-id class consistency.
  const auto t_start = Clock::now();
  std::vector<std::vector<Box>> boxes(n);
  std::vector<std::map<int, Transform>> box_world(n);
  std::map<int, int> class_of_id;
  for (size_t f = 0; f < n; ++f) {
    boxes[f] = ds.read_boxes(clip_name, clip.frames[f].id);
    std::sort(boxes[f].begin(), boxes[f].end(), [](const Box& a, const Box& b) { return a.id < b.id; });
    for (const Box& b : boxes[f]) {
      if (!b.center_m.allFinite() || !std::isfinite(b.yaw_rad) || !(b.size_m.minCoeff() > 0))
        throw InputError(where(f) + ": box " + std::to_string(b.id) + " has a NaN or non-positive size / pose");
      auto [it, fresh] = class_of_id.emplace(b.id, b.class_id);
      if (!fresh && it->second != b.class_id)
        throw InputError(where(f) + ": box " + std::to_string(b.id) + " has class " + std::to_string(b.class_id) +
                         " but class " + std::to_string(it->second) + " in an earlier frame");
    }
  }
  // Box world poses and the grids' coverage follow the poses (again after an alignment).
  std::optional<Coverage> coverage;
  auto place = [&]() {
    for (size_t f = 0; f < n; ++f)
      for (const Box& b : boxes[f]) box_world[f][b.id] = P.world_from_ego[f] * b.T_ego_from_box();
    coverage.emplace(P, grid);
  };
  place();
  const double cell_m = grid.voxel_m * opt.cell_fraction;
  const double r_min = 0.5 * rig.lidar.min_range_m, r_max = rig.lidar.max_range_m + 1.0;

  // ---- Pass 1: compensate, split, accumulate, mask_lidar.
  // with_mask false: the points only (the alignment pre-pass), no mask_lidar traversal.
  auto prepare = [&](size_t f, bool with_mask) {
    FramePrep out;
    const LidarSweep sw = ds.read_lidar(clip_name, clip.frames[f].id);
    out.points = sw.size();
    const Transform ego_f_from_world = P.world_from_ego[f].inverse();
    std::vector<uint8_t> mask(grid.num_voxels(), 0);
    const std::vector<Box>& bx = boxes[f];
    std::vector<Transform> box_from_world(bx.size());
    std::vector<Eigen::Vector3d> half(bx.size());
    for (size_t k = 0; k < bx.size(); ++k) half[k] = 0.5 * bx[k].size_m + Eigen::Vector3d::Constant(opt.box_margin_m);
    Transform world_from_lidar = Transform::Identity();
    Eigen::Vector3d origin_ego(0, 0, 0);
    long long last_bin = std::numeric_limits<long long>::min();
    out.static_p.reserve(sw.size());
    out.static_slot.reserve(sw.size());
    for (size_t i = 0; i < sw.size(); ++i) {
      // A return from the robot's own body observes nothing of the scene: no voxel, no mask_lidar.
      if (sw.label[i] == kEgoBodyLabel) {
        ++out.body;
        continue;
      }
      const Eigen::Vector3d p = sw.xyz_m[i].cast<double>();
      const double r = p.norm();
      if (!(r >= r_min && r <= r_max)) {
        ++out.out_of_range;
        continue;
      }
      const long long bin = std::llround(double(sw.time_s[i]) / kTimeStep_s);
      if (bin != last_bin) {
        last_bin = bin;
        const double t = bin * kTimeStep_s;
        size_t a, b;
        double s;
        P.bracket(f, t, &a, &b, &s);
        const Transform world_from_ego = interpolate(P.world_from_ego[a], P.world_from_ego[b], s);
        const Transform ego_from_rig = interpolate(P.ego_from_rig[a], P.ego_from_rig[b], s);
        world_from_lidar = world_from_ego * ego_from_rig * rig.lidar.T_ego_from_lidar;
        origin_ego = ego_f_from_world * world_from_lidar.translation();
        for (size_t k = 0; k < bx.size(); ++k) {
          const Transform& here = box_world[f].at(bx[k].id);
          const size_t other = a == f ? b : a;
          auto it = box_world[other].find(bx[k].id);
          Transform wb = here;
          if (other != f && it != box_world[other].end())
            wb = a == f ? interpolate(here, it->second, s) : interpolate(it->second, here, s);
          box_from_world[k] = wb.inverse();
        }
      }
      const Eigen::Vector3d pw = world_from_lidar * p;
      const Eigen::Vector3d pe = ego_f_from_world * pw;
      uint8_t* m = mask.data();
      if (with_mask)
        traverse(grid, origin_ego, pe - origin_ego, 1.0, [m](size_t v) {
          m[v] = 1;
          return true;
        });
      const int slot = label_slot(classes, sw.label[i]);
      int claimed = -1;
      Eigen::Vector3d q;
      for (size_t k = 0; k < bx.size() && claimed < 0; ++k) {
        q = box_from_world[k] * pw;
        if (std::abs(q.x()) <= half[k].x() && std::abs(q.y()) <= half[k].y() && std::abs(q.z()) <= half[k].z() &&
            (!bx[k].special_posture || sw.label[i] == bx[k].class_id))
          claimed = int(k);
      }
      if (claimed >= 0) {
        out.dyn_id.push_back(bx[claimed].id);
        out.dyn_p.push_back(q);
        out.dyn_slot.push_back(uint8_t(slot));
      } else {
        // A point that names a dynamic object but lies outside all of this frame's boxes.
        if (sw.instance[i] > 0 && class_of_id.count(sw.instance[i])) ++out.stray;
        if (!coverage->contains(pw)) {
          ++out.uncovered;
          continue;
        }
        out.static_p.push_back(pw);
        out.static_slot.push_back(uint8_t(slot));
      }
    }
    out.lidar_bits = pack_bits(mask);
    const std::string w = where(f);
    if (sw.size() == 0)
      out.warnings.push_back(w + ": no LiDAR points; annotated from the other frames, mask_lidar empty");
    else if (out.out_of_range > 0 && out.out_of_range + out.body == sw.size())
      out.warnings.push_back(w + ": all " + std::to_string(sw.size()) + " points lie outside the LiDAR range [" +
                             std::to_string(r_min) + ", " + std::to_string(r_max) +
                             "] m; annotated from the other frames, mask_lidar empty");
    else if (out.out_of_range > 0)
      out.warnings.push_back(w + ": dropped " + std::to_string(out.out_of_range) + " points outside the LiDAR range [" +
                             std::to_string(r_min) + ", " + std::to_string(r_max) + "] m");
    return out;
  };

  // ---- Motion alignment (align.h): the static points of every frame under the odometry poses,
  // registered frame to map; then the boxes and the coverage follow the aligned poses.
  if (opt.align == Alignment::kIcp) {
    std::vector<std::vector<Eigen::Vector3d>> static_ego(n);
    parallel_for(n, threads, 1, [&](size_t f, size_t, int) {
      const FramePrep fp = prepare(f, false);
      const Transform ego_from_world = P.world_from_ego[f].inverse();
      static_ego[f].reserve(fp.static_p.size());
      for (const auto& p : fp.static_p) static_ego[f].push_back(ego_from_world * p);
    });
    const std::vector<Transform> odometry = P.world_from_ego;
    P.world_from_ego = align_poses(static_ego, odometry, opt.align_options, &rep.alignment);
    for (size_t k = 0; k < rep.alignment.failed.size(); ++k)
      rep.warnings.push_back(where(rep.alignment.failed[k]) + ": alignment failed (" + rep.alignment.reasons[k] +
                             "); odometry increment kept");
    place();
  }
  if (opt.poses == PoseSource::kOdometry) {
    std::vector<Transform> truth, odometry;
    bool finite = true;
    for (const auto& fi : clip.frames) {
      truth.push_back(fi.T_world_from_ego);
      odometry.push_back(fi.T_world_from_ego_odom);
      finite = finite && is_finite(fi.T_world_from_ego);
    }
    if (finite) {  // a recording without ground-truth poses has nothing to compare with
      rep.odometry_error = pose_error(odometry, truth);
      if (opt.align != Alignment::kNone) rep.aligned_error = pose_error(P.world_from_ego, truth);
    }
  }

  CellCloud static_map(cell_m, S);
  std::map<int, CellCloud> objects;
  std::vector<std::vector<uint64_t>> lidar_bits(n);
  std::mutex report_mutex;
  ordered_pipeline<FramePrep>(
      n, threads, size_t(2 * threads + 2), [&](size_t f) { return prepare(f, true); },
      [&](size_t f, FramePrep& fp) {
        for (size_t i = 0; i < fp.static_p.size(); ++i) {
          if (static_map.add(fp.static_p[i], fp.static_slot[i])) ++rep.points_static;
          else ++rep.points_uncovered;  // beyond the cell range (+-52 km)
        }
        for (size_t i = 0; i < fp.dyn_p.size(); ++i) {
          auto it = objects.find(fp.dyn_id[i]);
          if (it == objects.end()) it = objects.emplace(fp.dyn_id[i], CellCloud(cell_m, S)).first;
          it->second.add(fp.dyn_p[i], fp.dyn_slot[i]);
        }
        rep.points += fp.points;
        rep.points_dynamic += fp.dyn_p.size();
        rep.points_out_of_range += fp.out_of_range;
        rep.points_body += fp.body;
        rep.points_uncovered += fp.uncovered;
        rep.points_stray += fp.stray;
        for (auto& w : fp.warnings) rep.warnings.push_back(std::move(w));
        lidar_bits[f] = std::move(fp.lidar_bits);
        if (progress) progress->advance();
      });
  rep.static_cells = static_map.size();
  rep.objects = objects.size();
  const auto t_mid = Clock::now();
  rep.seconds_pass1 = std::chrono::duration<double>(t_mid - t_start).count();

  // ---- Pass 2: per frame, transform + paste + vote, mask_camera, write.
  const std::vector<Eigen::Vector3f> static_c = static_map.centroids();
  std::map<int, std::vector<Eigen::Vector3f>> object_c;
  for (const auto& [id, cc] : objects) object_c[id] = cc.centroids();
  std::vector<RayTable> tables;
  std::vector<std::vector<int32_t>> table_pixels;
  for (const auto& cam : rig.cameras) {
    tables.push_back(reduced_ray_table(cam.model, opt.camera_stride));
    table_pixels.push_back(ray_pixels(cam.model, tables.back()));
  }
  std::vector<std::unique_ptr<VoxelVoter>> voters(threads);
  std::atomic<uint64_t> occupied{0};
  parallel_for(n, threads, 1, [&](size_t f, size_t, int t) {
    if (!voters[t]) voters[t] = std::make_unique<VoxelVoter>(grid, classes);
    VoxelVoter& vv = *voters[t];
    vv.reset();
    const Eigen::Isometry3f ego_from_world = P.world_from_ego[f].inverse().cast<float>();
    const Eigen::Matrix3f R = ego_from_world.linear();
    const Eigen::Vector3f tr = ego_from_world.translation();
    for (size_t i = 0; i < static_c.size(); ++i) vv.add_counts(R * static_c[i] + tr, static_map.counts(i));
    for (const Box& b : boxes[f]) {
      auto it = objects.find(b.id);
      if (it == objects.end()) continue;
      const Eigen::Isometry3f ego_from_box = b.T_ego_from_box().cast<float>();
      const auto& cs = object_c.at(b.id);
      for (size_t i = 0; i < cs.size(); ++i) vv.add_counts(ego_from_box * cs[i], it->second.counts(i));
    }
    OccupancyFrame occ;
    occ.dims = grid.dims;
    occupied += vv.finish(&occ.semantics);
    occ.instances = object_instances(vv, occ.semantics, boxes[f], objects, object_c);
    occ.mask_camera.assign(grid.num_voxels(), 0);
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      const Transform T_ego_from_cam = P.ego_from_rig[f] * rig.cameras[c].T_ego_from_cam;
      const cv::Mat self = ds.read_self_mask(clip_name, clip.frames[f].id, rig.cameras[c].name);
      if (self.empty())
        mark_camera_visible(grid, occ.semantics, classes.free_id, T_ego_from_cam, tables[c], &occ.mask_camera);
      else
        mark_camera_visible(grid, occ.semantics, classes.free_id, T_ego_from_cam,
                            without_self_pixels(tables[c], table_pixels[c], self), &occ.mask_camera);
    }
    occ.mask_lidar.resize(grid.num_voxels());
    const auto& bits = lidar_bits[f];
    for (size_t v = 0; v < occ.mask_lidar.size(); ++v) occ.mask_lidar[v] = (bits[v >> 6] >> (v & 63)) & 1;
    if (opt.write_labels) write_occupancy(ds.labels_path(clip_name, clip.frames[f].id), occ);
    std::lock_guard<std::mutex> lk(report_mutex);
    if (opt.write_labels) ++rep.frames_written;
    if (on_frame) on_frame(f, occ);
    if (progress) progress->advance();
  });
  rep.occupied_voxels = occupied;
  rep.seconds_pass2 = std::chrono::duration<double>(Clock::now() - t_mid).count();
  return rep;
}

}  // namespace hocc::annotate
