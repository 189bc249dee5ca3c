#include "data/annotate/align.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <omp.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/RobustKernel.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include "core/error.h"
#include "core/stats.h"

namespace hocc::annotate {

namespace reg = open3d::pipelines::registration;
using open3d::geometry::PointCloud;

Alignment parse_alignment(const std::string& s) {
  if (s == "none") return Alignment::kNone;
  if (s == "icp") return Alignment::kIcp;
  throw InputError("--align: '" + s + "' is not one of none, icp");
}

namespace {

constexpr double kRadToDeg = 57.29577951308232;

double rotation_deg(const Transform& T) {
  const Eigen::AngleAxisd aa(T.rotation());
  return std::abs(aa.angle()) * kRadToDeg;
}

// The map at one ICP scale: downsampled, with normals (point-to-plane needs the target's).
std::shared_ptr<PointCloud> map_at(const PointCloud& map, double voxel, const AlignOptions& opt) {
  std::shared_ptr<PointCloud> m = map.VoxelDownSample(voxel);
  m->EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(opt.normal_radius * voxel, 30), false);
  return m;
}

}  // namespace

void check_align_options(const AlignOptions& opt) {
  const std::vector<double>& sc = opt.voxel_sizes_m;
  // A scale is a voxel edge of the ICP's downsampled clouds: from a centimetre (finer only adds
  // noise-level points) to two metres (coarser has no structure left indoors), coarse to fine.
  bool ok = !sc.empty();
  for (size_t i = 0; i < sc.size(); ++i) ok = ok && sc[i] >= 0.01 && sc[i] <= 2.0 && (i == 0 || sc[i] < sc[i - 1]);
  if (ok) return;
  std::string got;
  for (double v : sc) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    got += (got.empty() ? "" : ",") + std::string(b);
  }
  throw InputError("annotate: align scales must be 0.01..2 m, coarse to fine (decreasing), got '" + got + "'");
}

std::vector<Transform> align_poses(const std::vector<std::vector<Eigen::Vector3d>>& static_ego,
                                   const std::vector<Transform>& odometry, const AlignOptions& opt,
                                   AlignReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  // Open3D reduces over OpenMP threads in no fixed order: one thread gives the same bytes on
  // every run (the frames are sequential anyway: each registers against the ones before it).
  struct OneThread {
    int before = omp_get_max_threads();
    OneThread() { omp_set_num_threads(1); }
    ~OneThread() { omp_set_num_threads(before); }
  } one_thread;
  const size_t n = odometry.size();
  if (static_ego.size() != n) throw InputError("align_poses: one point set per pose is needed");
  check_align_options(opt);
  AlignReport rep;
  std::vector<Transform> out(n);
  if (n == 0) {
    if (report) *report = rep;
    return out;
  }
  const double finest = opt.voxel_sizes_m.back();
  out[0] = odometry[0];
  rep.fitness.push_back(1.0);
  rep.rmse_m.push_back(0.0);
  PointCloud map;
  auto add_to_map = [&](size_t f) {
    PointCloud c(static_ego[f]);
    c.Transform(out[f].matrix());
    map += c;
    map = *map.VoxelDownSample(0.5 * finest);  // bounded by the explored surface, not the frame count
  };
  add_to_map(0);
  for (size_t f = 1; f < n; ++f) {
    // Start: the previous aligned pose moved by the odometry increment (odometry is good locally).
    const Transform start = out[f - 1] * (odometry[f - 1].inverse() * odometry[f]);
    Eigen::Matrix4d T = start.matrix();
    const PointCloud src(static_ego[f]);
    std::string failure;
    double fitness = 0, rmse = 0;
    if (src.points_.empty() || map.points_.empty()) failure = "no static points";
    for (size_t s = 0; s < opt.voxel_sizes_m.size() && failure.empty(); ++s) {
      const double v = opt.voxel_sizes_m[s];
      const std::shared_ptr<PointCloud> tgt = map_at(map, v, opt);
      const std::shared_ptr<PointCloud> sv = src.VoxelDownSample(v);
      const reg::TransformationEstimationPointToPlane est(std::make_shared<reg::TukeyLoss>(opt.tukey * v));
      const reg::RegistrationResult r = reg::RegistrationICP(*sv, *tgt, opt.max_correspondence * v, T, est,
                                                             reg::ICPConvergenceCriteria(1e-6, 1e-6, opt.iterations));
      T = r.transformation_;
      fitness = r.fitness_;
      rmse = r.inlier_rmse_;
    }
    Transform aligned;
    aligned.matrix() = T;
    const Transform jump = start.inverse() * aligned;
    if (failure.empty() && fitness < opt.min_fitness)
      failure = "fitness " + std::to_string(fitness) + " < " + std::to_string(opt.min_fitness);
    if (failure.empty() && (jump.translation().norm() > opt.max_jump_m || rotation_deg(jump) > opt.max_jump_deg))
      failure = "correction " + std::to_string(jump.translation().norm()) + " m / " +
                std::to_string(rotation_deg(jump)) + " deg above the thresholds";
    if (failure.empty()) {
      out[f] = aligned;
    } else {
      out[f] = start;
      rep.failed.push_back(f);
      rep.reasons.push_back(failure);
    }
    rep.fitness.push_back(fitness);
    rep.rmse_m.push_back(rmse);
    add_to_map(f);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = std::move(rep);
  return out;
}

PoseErrorStats pose_error(const std::vector<Transform>& poses, const std::vector<Transform>& truth) {
  if (poses.size() != truth.size()) throw InputError("pose_error: pose lists differ in length");
  PoseErrorStats st;
  if (poses.empty()) return st;
  std::vector<double> tr, yaw;
  const Transform p0 = poses[0].inverse(), t0 = truth[0].inverse();
  for (size_t f = 0; f < poses.size(); ++f) {
    const Transform e = (t0 * truth[f]).inverse() * (p0 * poses[f]);
    tr.push_back(e.translation().norm());
    yaw.push_back(std::abs(yaw_of(e)) * kRadToDeg);
  }
  auto fill = [](const std::vector<double>& v, double* med, double* p95, double* mx) {
    *med = percentile(v, 0.5);
    *p95 = percentile(v, 0.95);
    *mx = percentile(v, 1.0);
  };
  fill(tr, &st.trans_median_m, &st.trans_p95_m, &st.trans_max_m);
  fill(yaw, &st.yaw_median_deg, &st.yaw_p95_deg, &st.yaw_max_deg);
  return st;
}

}  // namespace hocc::annotate
