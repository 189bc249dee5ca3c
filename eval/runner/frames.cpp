// Dataset frames -> network inputs and targets (see frames.h).
#include "eval/runner/frames.h"

#include <algorithm>
#include <cmath>

namespace hocc::runner {

namespace {

torch::Tensor to_tensor(const Transform& T) {
  torch::Tensor t = torch::empty({4, 4}, torch::kFloat64);
  auto a = t.accessor<double, 2>();
  const Eigen::Matrix4d m = T.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a[r][c] = m(r, c);
  return t;
}

std::string frame_where(const Dataset& d, const std::string& clip, const std::string& frame) {
  return (d.root() / clip / frame).string();
}

}  // namespace

size_t FrameSample::bytes() const {
  size_t n = 0;
  for (const auto* t : {&images, &points, &point_labels, &T_ego_from_cam, &T_world_from_ego, &target})
    if (t->defined()) n += size_t(t->numel()) * t->element_size();
  return n;
}

std::pair<Transform, Transform> odometry_at(const ClipInfo& clip, double t_s) {
  const auto& f = clip.frames;
  if (f.empty()) return {Transform::Identity(), Transform::Identity()};
  if (t_s <= f.front().timestamp_s) return {f.front().T_world_from_ego_odom, f.front().T_ego_from_rig};
  if (t_s >= f.back().timestamp_s) return {f.back().T_world_from_ego_odom, f.back().T_ego_from_rig};
  const auto it =
      std::upper_bound(f.begin(), f.end(), t_s, [](double t, const FrameInfo& fi) { return t < fi.timestamp_s; });
  const FrameInfo& b = *it;
  const FrameInfo& a = *(it - 1);
  const double s = (t_s - a.timestamp_s) / std::max(1e-9, b.timestamp_s - a.timestamp_s);
  return {interpolate(a.T_world_from_ego_odom, b.T_world_from_ego_odom, s),
          interpolate(a.T_ego_from_rig, b.T_ego_from_rig, s)};
}

FrameLoader::FrameLoader(const Dataset& dataset, std::vector<std::string> clips, LoaderOptions opt)
    : dataset_(dataset), clips_(std::move(clips)), opt_(std::move(opt)) {
  for (const auto& c : dataset_.rig().cameras) cameras_.push_back(c.model);
  if (opt_.undistort_images)
    for (const auto& c : cameras_) undistorters_.emplace_back(c);  // the remap tables, built once
  for (const auto& c : clips_) dataset_.clip(c);                   // throws for an unknown clip
  // Cache when the decoded set fits: images + LiDAR (a full sweep) + targets per frame.
  const auto& lidar = dataset_.rig().lidar;
  const double img = double(cameras_.size()) * 3 * double(opt_.image_size.first * opt_.image_size.second) * 4;
  const double pts = double(lidar.elevations_deg.size()) * lidar.num_azimuths() * 16;
  const auto& dims = dataset_.grid().dims;
  const double s3 = double(opt_.output_stride * opt_.output_stride * opt_.output_stride);
  const double lab = opt_.need_labels ? double(dims.x()) * dims.y() * dims.z() / s3 : 0;
  size_t frames = 0;
  for (int n : frames_per_clip()) frames += size_t(n);
  cache_enabled_ = double(frames) * (img + pts + lab) <= double(opt_.cache_max_mb) * 1e6;
}

std::vector<int> FrameLoader::frames_per_clip() const {
  std::vector<int> n;
  for (const auto& c : clips_) n.push_back(int(dataset_.clip(c).frames.size()));
  return n;
}

FrameSample FrameLoader::get(int clip, int frame) {
  if (!cache_enabled_) return load(clip, frame);
  const auto key = std::make_pair(clip, frame);
  auto it = cache_.find(key);
  if (it == cache_.end()) it = cache_.emplace(key, load(clip, frame)).first;
  return it->second;
}

torch::Tensor FrameLoader::lidar_points(int clip, int frame, torch::Tensor* labels) const {
  const ClipInfo& ci = clip_info(clip);
  const FrameInfo& fi = ci.frames[size_t(frame)];
  const LidarSweep sw = dataset_.read_lidar(ci.name, fi.id);
  const Transform T_ego_from_lidar = dataset_.rig().lidar.T_ego_from_lidar;
  const Transform T_static = fi.T_ego_from_rig * T_ego_from_lidar;
  const Transform T_ego_from_world = fi.T_world_from_ego_odom.inverse();
  torch::Tensor out = torch::empty({int64_t(sw.size()), 4}, torch::kFloat32);
  float* o = out.data_ptr<float>();
  torch::Tensor lab = labels ? torch::empty({int64_t(sw.size())}, torch::kUInt8) : torch::Tensor();
  uint8_t* lo = labels ? lab.data_ptr<uint8_t>() : nullptr;
  const bool has_labels = sw.label.size() == sw.size();
  // De-skew: per 1 ms time bin, the sensor pose at capture time (odometry + head tilt
  // interpolated between frames) mapped into the frame's ego frame.
  std::map<long long, Eigen::Matrix4f> bins;
  int64_t n = 0;
  for (size_t i = 0; i < sw.size(); ++i) {
    const Eigen::Vector3f& p = sw.xyz_m[i];
    if (!p.allFinite() || !std::isfinite(sw.intensity[i])) continue;
    if (has_labels && sw.label[i] == kEgoBodyLabel) continue;  // the robot's own body, not the scene
    Eigen::Vector3f q;
    if (opt_.motion_compensation && sw.time_s[i] != 0.0f) {
      const long long bin = std::llround(double(sw.time_s[i]) * 1000.0);
      auto it = bins.find(bin);
      if (it == bins.end()) {
        const auto [T_world_from_ego_t, T_tilt_t] = odometry_at(ci, fi.timestamp_s + double(bin) / 1000.0);
        const Transform T = T_ego_from_world * T_world_from_ego_t * T_tilt_t * T_ego_from_lidar;
        it = bins.emplace(bin, T.matrix().cast<float>()).first;
      }
      q = it->second.topLeftCorner<3, 3>() * p + it->second.topRightCorner<3, 1>();
    } else {
      q = (T_static * p.cast<double>()).cast<float>();
    }
    o[4 * n + 0] = q.x();
    o[4 * n + 1] = q.y();
    o[4 * n + 2] = q.z();
    o[4 * n + 3] = std::clamp(sw.intensity[i], 0.0f, 1.0f);
    if (lo) lo[n] = has_labels ? sw.label[i] : uint8_t(255);
    ++n;
  }
  if (labels) *labels = lab.narrow(0, 0, n).clone();
  return out.narrow(0, 0, n).clone();
}

FrameSample FrameLoader::load(int clip, int frame) const {
  const ClipInfo& ci = clip_info(clip);
  if (frame < 0 || size_t(frame) >= ci.frames.size()) throw std::out_of_range("frame index");
  const FrameInfo& fi = ci.frames[size_t(frame)];
  FrameSample s;
  const auto& cams = dataset_.rig().cameras;
  const auto [W, H] = opt_.image_size;
  if (W > 0 && H > 0) {
    std::vector<torch::Tensor> imgs;
    for (size_t i = 0; i < cams.size(); ++i) {
      cv::Mat raw = dataset_.read_image(ci.name, fi.id, cams[i].name);
      if (!undistorters_.empty()) raw = undistorters_[i].apply(raw);
      imgs.push_back(models::image_to_tensor(raw, W, H));
    }
    s.images = torch::stack(imgs);
  }
  s.points = lidar_points(clip, frame, opt_.need_labels ? &s.point_labels : nullptr);
  std::vector<torch::Tensor> T;
  for (const auto& c : cams) T.push_back(to_tensor(fi.T_ego_from_rig * c.T_ego_from_cam));
  s.T_ego_from_cam = torch::stack(T);
  s.T_world_from_ego = to_tensor(fi.T_world_from_ego_odom);
  if (opt_.need_labels) {
    if (!dataset_.has_labels(ci.name, fi.id))
      throw InputError(where_what(frame_where(dataset_, ci.name, fi.id),
                                  "no labels.npz (run `hocc annotate --data " + dataset_.root().string() + "` first)"));
    OccupancyFrame occ = dataset_.read_labels(ci.name, fi.id);
    const bool cam = opt_.label_mask == "camera" || opt_.label_mask == "camera_and_lidar";
    const bool lid = opt_.label_mask == "lidar" || opt_.label_mask == "camera_and_lidar";
    const std::string lp = dataset_.labels_path(ci.name, fi.id).string();
    if (cam && occ.mask_camera.size() != occ.size())
      throw InputError(where_what(lp, "train.label_mask '" + opt_.label_mask + "' needs mask_camera, which is absent"));
    if (lid && occ.mask_lidar.size() != occ.size())
      throw InputError(where_what(lp, "train.label_mask '" + opt_.label_mask + "' needs mask_lidar, which is absent"));
    const uint8_t ignore = dataset_.classes().ignore_id;
    for (size_t i = 0; i < occ.size(); ++i)
      if ((cam && !occ.mask_camera[i]) || (lid && !occ.mask_lidar[i])) occ.semantics[i] = ignore;
    const auto& d = occ.dims;
    torch::Tensor lab = torch::from_blob(occ.semantics.data(), {1, d.x(), d.y(), d.z()}, torch::kUInt8);
    const int64_t st = opt_.output_stride;
    if (d.x() % st || d.y() % st || d.z() % st)
      throw InputError(where_what(lp, "grid " + std::to_string(d.x()) + " x " + std::to_string(d.y()) + " x " +
                                          std::to_string(d.z()) + " is not divisible by the model's output_stride " +
                                          std::to_string(st)));
    s.target = models::downsample_labels(lab, st, dataset_.classes().free_id, ignore)[0].to(torch::kUInt8).contiguous();
  }
  return s;
}

torch::Tensor labels_from_logits(const torch::Tensor& logits, int64_t s) {
  torch::Tensor l = logits.argmax(1).to(torch::kUInt8);
  if (s == 1) return l.contiguous();
  return l.repeat_interleave(s, 1).repeat_interleave(s, 2).repeat_interleave(s, 3).contiguous();
}

models::FrameBatch FrameLoader::collate(const std::vector<FrameSample>& samples,
                                        const std::vector<bool>& sequence_start) const {
  models::FrameBatch b;
  std::vector<torch::Tensor> imgs, T, poses;
  for (const auto& s : samples) {
    if (s.images.defined()) imgs.push_back(s.images);
    b.points.push_back(s.points);
    if (s.point_labels.defined()) b.point_labels.push_back(s.point_labels);
    T.push_back(s.T_ego_from_cam);
    poses.push_back(s.T_world_from_ego);
  }
  if (!imgs.empty()) b.images = torch::stack(imgs);
  b.cameras = cameras_;
  b.T_ego_from_cam = torch::stack(T);
  b.T_world_from_ego = torch::stack(poses);
  b.sequence_start = torch::empty({int64_t(samples.size())}, torch::kBool);
  for (size_t i = 0; i < samples.size(); ++i) b.sequence_start[int64_t(i)] = bool(sequence_start[i]);
  return b;
}

torch::Tensor FrameLoader::targets(const std::vector<FrameSample>& samples) {
  std::vector<torch::Tensor> t;
  for (const auto& s : samples) t.push_back(s.target.to(torch::kLong));
  return torch::stack(t);
}

}  // namespace hocc::runner
