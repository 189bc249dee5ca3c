#include "data/dataset.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/config_base.h"
#include "core/config.h"
#include "core/error.h"
#include "core/names.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hocc {

// ---------------------------------------------------------------- boxes and sweeps

Transform Box::T_ego_from_box() const { return make_transform_rpy(center_m, 0.0, 0.0, yaw_rad); }

bool Box::contains(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d q = T_ego_from_box().inverse() * p;
  return std::abs(q.x()) <= 0.5 * size_m.x() + margin && std::abs(q.y()) <= 0.5 * size_m.y() + margin &&
         std::abs(q.z()) <= 0.5 * size_m.z() + margin;
}

void LidarSweep::reserve(size_t n) {
  xyz_m.reserve(n);
  intensity.reserve(n);
  ring.reserve(n);
  time_s.reserve(n);
  label.reserve(n);
  instance.reserve(n);
}

void LidarSweep::push_back(const Eigen::Vector3f& p, float inten, uint16_t r, float t, uint8_t l, int32_t inst) {
  xyz_m.push_back(p);
  intensity.push_back(inten);
  ring.push_back(r);
  time_s.push_back(t);
  label.push_back(l);
  instance.push_back(inst);
}

// ---------------------------------------------------------------- JSON helpers

namespace {

json read_json(const fs::path& p) { return parse_json(read_file(p), p.string()); }

const json& jget(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + ": missing field '" + key + "'");
  return j.at(key);
}

double jnum(const json& j, const std::string& key, const std::string& where) {
  const json& v = jget(j, key, where);
  if (!v.is_number()) throw InputError(where + ": field '" + key + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(where + ": field '" + key + "' is NaN or Inf");
  return d;
}

Eigen::Vector3d jvec3(const json& j, const std::string& key, const std::string& where) {
  const json& v = jget(j, key, where);
  if (!v.is_array() || v.size() != 3) throw InputError(where + ": field '" + key + "' must be 3 numbers");
  Eigen::Vector3d out;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number()) throw InputError(where + ": field '" + key + "' must be 3 numbers");
    out[k] = v[k].get<double>();
  }
  if (!out.allFinite()) throw InputError(where + ": field '" + key + "' holds NaN or Inf");
  return out;
}

Transform jpose(const json& j, const std::string& key, const std::string& where) {
  const json& v = jget(j, key, where);
  std::vector<double> m;
  if (!v.is_array()) throw InputError(where + ": field '" + key + "' must be 16 numbers (row-major 4x4)");
  for (const auto& x : v) {
    if (x.is_null()) {
      m.push_back(std::nan(""));  // JSON has no NaN: numpy/json writers emit null or NaN text
    } else if (!x.is_number()) {
      throw InputError(where + ": field '" + key + "' must be 16 numbers (row-major 4x4)");
    } else {
      m.push_back(x.get<double>());
    }
  }
  return from_row_major(m, where + ": " + key);
}

json pose_json(const Transform& T) {
  json a = json::array();
  for (double v : to_row_major(T)) a.push_back(v);
  return a;
}

std::string dump(const json& j) { return j.dump(1) + "\n"; }

}  // namespace

// ---------------------------------------------------------------- Dataset

bool Dataset::is_dataset(const fs::path& root) { return fs::is_regular_file(root / "dataset.yaml"); }

Dataset Dataset::open(const fs::path& root) {
  Dataset d;
  d.root_ = root;
  if (!fs::is_directory(root)) throw InputError(root.string() + ": dataset folder not found");
  const ConfigNode meta = ConfigNode::load_file(root / "dataset.yaml");
  const std::string format = meta.get<std::string>("format");
  if (format != "hocc-dataset") meta.fail_key("format", "expected 'hocc-dataset', got '" + format + "'");
  const int version = meta.get<int>("version");
  if (version != 1) meta.fail_key("version", "this hocc reads version 1, got " + std::to_string(version));
  d.meta_.name = meta.get<std::string>("name");
  d.meta_.scene_type = meta.get<std::string>("scene_type", "unknown");
  d.meta_.frame_rate_hz = meta.get<double>("frame_rate_hz", 10.0);
  if (!(d.meta_.frame_rate_hz > 0)) meta.fail_key("frame_rate_hz", "expected a positive rate");
  d.meta_.image_format = meta.get<std::string>("image_format", "png");
  if (d.meta_.image_format != "png" && d.meta_.image_format != "jpg")
    meta.fail_key("image_format", "expected png or jpg");
  d.grid_ = GridSpec::from_config(meta.child("grid"));
  d.meta_.clips = meta.get<std::vector<std::string>>("clips");
  const std::set<std::string> all(d.meta_.clips.begin(), d.meta_.clips.end());
  if (all.size() != d.meta_.clips.size()) meta.fail_key("clips", "a clip is listed twice");
  for (const auto& c : d.meta_.clips)  // clip names are folder names: none may leave the dataset
    if (!is_safe_name(c)) meta.fail_key("clips", "clip name '" + c + "': expected " + kSafeNameRule);
  if (meta.has("splits")) {
    const ConfigNode sp = meta.child("splits");
    for (const auto& k : sp.keys()) {
      auto names = sp.get<std::vector<std::string>>(k);
      for (const auto& n : names)
        if (!all.count(n)) sp.fail_key(k, "clip '" + n + "' is not in the clips list");
      d.meta_.splits[k] = std::move(names);
    }
  }
  if (meta.has("provenance")) {  // free-form record of how the data was made; kept, not interpreted
    const YAML::Node prov = meta.child("provenance").yaml();
    if (!prov.IsMap()) meta.fail_key("provenance", "expected a map");
    d.meta_.provenance_yaml = YAML::Dump(prov);
  }
  meta.finish();

  d.labels_incomplete_ = fs::exists(root / kAnnotatingMarker);
  d.classes_ = ClassSet::load(root / "classes.yaml");
  d.rig_ = Rig::load(root / "rig.yaml");

  for (const auto& name : d.meta_.clips) d.clips_.push_back(read_clip(root / name / "clip.json", name));
  return d;
}

ClipInfo Dataset::read_clip(const fs::path& cj, const std::string& name) {
  const std::string where = cj.string();
  if (!fs::exists(cj)) throw InputError(where + ": clip '" + name + "' has no clip.json");
  const json j = read_json(cj);
  ClipInfo c;
  c.name = name;
  if (j.contains("scene") && j["scene"].is_string()) c.scene = j["scene"].get<std::string>();
  const json& frames = jget(j, "frames", where);
  if (!frames.is_array() || frames.empty()) throw InputError(where + ": 'frames' must be a non-empty list");
  std::set<std::string> ids;
  for (size_t i = 0; i < frames.size(); ++i) {
    const json& f = frames[i];
    FrameInfo fi;
    const std::string fw = where + ": frames[" + std::to_string(i) + "]";
    const json& id = jget(f, "id", fw);
    if (!id.is_string() || id.get<std::string>().empty()) throw InputError(fw + ": 'id' must be a non-empty string");
    fi.id = id.get<std::string>();
    if (!is_safe_name(fi.id))  // frame ids are folder names: none may leave the clip
      throw InputError(fw + ": 'id' '" + fi.id + "': expected " + kSafeNameRule);
    if (!ids.insert(fi.id).second) throw InputError(fw + ": frame id '" + fi.id + "' is used twice");
    const std::string fw2 = where + ": frame " + fi.id;
    fi.timestamp_s = jnum(f, "timestamp_s", fw2);
    if (!c.frames.empty() && !(fi.timestamp_s > c.frames.back().timestamp_s))
      throw InputError(fw2 + ": timestamp_s must increase from frame to frame");
    fi.T_world_from_ego = jpose(f, "T_world_from_ego", fw2);
    fi.T_world_from_ego_odom =
        f.contains("T_world_from_ego_odom") ? jpose(f, "T_world_from_ego_odom", fw2) : fi.T_world_from_ego;
    if (f.contains("T_ego_from_rig")) {
      fi.T_ego_from_rig = jpose(f, "T_ego_from_rig", fw2);
      if (fi.T_ego_from_rig.translation().norm() > 1e-9)
        throw InputError(fw2 + ": T_ego_from_rig must be a pure rotation (head tilt)");
    }
    c.frames.push_back(std::move(fi));
  }
  return c;
}

namespace {

// A PNG or JPEG decoded from memory once its frame is checked: a truncated file would make the
// codec library print its own error on stderr before ours (and a PNG must end with IEND, a JPEG
// with EOI, so truncation is caught here).
cv::Mat decode_image(const fs::path& p, int flags) {
  const std::string bytes = read_file(p);
  const auto starts = [&](const std::string& m) { return bytes.compare(0, m.size(), m) == 0; };
  const auto ends = [&](const std::string& m) {
    return bytes.size() >= m.size() && bytes.compare(bytes.size() - m.size(), m.size(), m) == 0;
  };
  if (starts("\x89PNG\r\n\x1a\n")) {
    if (!ends(std::string("IEND\xae\x42\x60\x82", 8)))
      throw InputError(p.string() + ": PNG is truncated (no IEND chunk at its end)");
  } else if (starts("\xff\xd8")) {
    // EOI within the last 16 bytes: some writers pad after it.
    const size_t eoi = bytes.rfind("\xff\xd9");
    if (eoi == std::string::npos || eoi + 16 < bytes.size())
      throw InputError(p.string() + ": JPEG is truncated (no end-of-image marker at its end)");
  } else {
    throw InputError(p.string() + ": not a PNG or JPEG file");
  }
  return cv::imdecode(cv::Mat(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), flags);
}

}  // namespace

const ClipInfo& Dataset::clip(const std::string& name) const {
  for (const auto& c : clips_)
    if (c.name == name) return c;
  throw InputError(root_.string() + ": no clip named '" + name + "'");
}

std::vector<std::string> Dataset::split(const std::string& name) const {
  if (name == "all") return meta_.clips;
  auto it = meta_.splits.find(name);
  if (it == meta_.splits.end()) throw InputError(root_.string() + ": dataset has no split '" + name + "'");
  return it->second;
}

fs::path Dataset::frame_dir(const std::string& clip, const std::string& frame) const { return root_ / clip / frame; }
fs::path Dataset::labels_path(const std::string& clip, const std::string& frame) const {
  return frame_dir(clip, frame) / "labels.npz";
}
bool Dataset::has_labels(const std::string& clip, const std::string& frame) const {
  return fs::exists(labels_path(clip, frame));
}

LidarSweep Dataset::read_lidar(const std::string& clip, const std::string& frame) const {
  const fs::path p = frame_dir(clip, frame) / "lidar.pcd";
  LidarSweep s = read_pcd(p);
  const std::string where = p.string();
  const size_t beams = rig_.lidar.elevations_deg.size();
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.label[i] >= classes_.num_ids() && s.label[i] != classes_.ignore_id && s.label[i] != kEgoBodyLabel)
      throw InputError(where + ": point " + std::to_string(i) + " has label " + std::to_string(s.label[i]) +
                       ", not a class of '" + classes_.name + "'");
    if (s.ring[i] >= beams)
      throw InputError(where + ": point " + std::to_string(i) + " has ring " + std::to_string(s.ring[i]) +
                       " but the rig's LiDAR has " + std::to_string(beams) + " beams");
    if (!std::isfinite(s.time_s[i]) || !std::isfinite(s.intensity[i]))
      throw InputError(where + ": point " + std::to_string(i) + " has NaN time or intensity");
  }
  return s;
}

std::vector<Box> Dataset::read_boxes(const std::string& clip, const std::string& frame) const {
  const fs::path p = frame_dir(clip, frame) / "boxes.json";
  const std::string where = p.string();
  const json j = read_json(p);
  const json& arr = jget(j, "boxes", where);
  if (!arr.is_array()) throw InputError(where + ": 'boxes' must be a list");
  std::vector<Box> out;
  std::set<int> ids;
  for (size_t i = 0; i < arr.size(); ++i) {
    const json& b = arr[i];
    const std::string bw = where + ": boxes[" + std::to_string(i) + "]";
    Box box;
    box.id = static_cast<int>(jnum(b, "id", bw));
    if (box.id <= 0) throw InputError(bw + ": 'id' must be a positive instance id");
    if (!ids.insert(box.id).second) throw InputError(bw + ": id " + std::to_string(box.id) + " is used twice");
    box.class_id = static_cast<int>(jnum(b, "class_id", bw));
    if (box.class_id < 0 || box.class_id >= classes_.num_ids() || box.class_id == classes_.free_id)
      throw InputError(bw + ": 'class_id' " + std::to_string(box.class_id) + " is not an object class");
    box.center_m = jvec3(b, "center_m", bw);
    box.size_m = jvec3(b, "size_m", bw);
    if (!(box.size_m.minCoeff() > 0)) throw InputError(bw + ": 'size_m' must be positive on every axis");
    box.yaw_rad = jnum(b, "yaw_rad", bw);
    if (b.contains("special_posture")) box.special_posture = b["special_posture"].get<bool>();
    out.push_back(box);
  }
  return out;
}

cv::Mat Dataset::read_image(const std::string& clip, const std::string& frame, const std::string& camera) const {
  const CameraSensor& cam = rig_.camera(camera);
  const fs::path p = frame_dir(clip, frame) / (camera + "." + meta_.image_format);
  if (!fs::exists(p)) throw InputError(p.string() + ": image not found (camera '" + camera + "')");
  cv::Mat img = decode_image(p, cv::IMREAD_COLOR);
  if (img.empty()) throw InputError(p.string() + ": not a readable image");
  if (img.cols != cam.model.width || img.rows != cam.model.height)
    throw InputError(p.string() + ": image is " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                     " but rig.yaml calibrates camera '" + camera + "' at " + std::to_string(cam.model.width) + " x " +
                     std::to_string(cam.model.height));
  return img;
}

cv::Mat Dataset::read_self_mask(const std::string& clip, const std::string& frame, const std::string& camera) const {
  const CameraSensor& cam = rig_.camera(camera);
  const fs::path p = frame_dir(clip, frame) / "self_mask" / (camera + ".png");
  if (!fs::exists(p)) return cv::Mat();
  cv::Mat m = decode_image(p, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.type() != CV_8UC1) throw InputError(p.string() + ": not a readable 8-bit single-channel PNG");
  if (m.cols != cam.model.width || m.rows != cam.model.height)
    throw InputError(p.string() + ": self-mask is " + std::to_string(m.cols) + " x " + std::to_string(m.rows) +
                     " but rig.yaml calibrates camera '" + camera + "' at " + std::to_string(cam.model.width) + " x " +
                     std::to_string(cam.model.height));
  double hi = 0;
  cv::minMaxLoc(m, nullptr, &hi);
  if (hi <= 1) return m;
  // A 1-bit PNG (as the simulator writes them) decodes as 0 / 255, and so may an 8-bit mask made
  // for viewing; anything else is not a mask.
  std::vector<cv::Point> where;
  cv::findNonZero((m != 0) & (m != 255), where);
  if (!where.empty())
    throw InputError(p.string() + ": self-mask holds " + std::to_string(int(m.at<uint8_t>(where[0]))) +
                     " (expected 0 or 1, or 0 or 255)");
  return m / 255;
}

OccupancyFrame Dataset::read_labels(const std::string& clip, const std::string& frame) const {
  if (labels_incomplete_)
    throw InputError((root_ / kAnnotatingMarker).string() +
                     ": the labels are incomplete (a `hocc annotate` run was interrupted); run it again");
  OccupancyFrame o = read_occupancy(labels_path(clip, frame), grid_.dims, true);
  const std::string where = labels_path(clip, frame).string();
  for (size_t i = 0; i < o.semantics.size(); ++i) {
    const uint8_t v = o.semantics[i];
    if (v >= classes_.num_ids() && v != classes_.ignore_id)
      throw InputError(where + ": 'semantics' holds label " + std::to_string(v) + ", not a class of '" + classes_.name +
                       "'");
  }
  return o;
}

void Dataset::validate_all(bool check_labels) const {
  for (const auto& c : clips_) {
    if (!fs::is_directory(root_ / c.name)) throw InputError((root_ / c.name).string() + ": clip folder missing");
    for (const auto& f : c.frames) {
      if (!fs::is_directory(frame_dir(c.name, f.id)))
        throw InputError(frame_dir(c.name, f.id).string() + ": frame folder missing (clip " + c.name + ", frame " +
                         f.id + ")");
      for (const auto& cam : rig_.cameras) {
        read_image(c.name, f.id, cam.name);
        read_self_mask(c.name, f.id, cam.name);
      }
      const LidarSweep s = read_lidar(c.name, f.id);
      const auto boxes = read_boxes(c.name, f.id);
      std::set<int> ids;
      for (const auto& b : boxes) ids.insert(b.id);
      for (size_t i = 0; i < s.size(); ++i)
        if (s.instance[i] > 0 && !ids.count(s.instance[i]))
          throw InputError((frame_dir(c.name, f.id) / "lidar.pcd").string() + ": point " + std::to_string(i) +
                           " belongs to instance " + std::to_string(s.instance[i]) +
                           ", which has no box in boxes.json");
      if (check_labels || has_labels(c.name, f.id)) read_labels(c.name, f.id);
    }
  }
}

// ---------------------------------------------------------------- DatasetWriter

namespace {
std::string meta_yaml(const DatasetMeta& m, const GridSpec& g) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "# hocc dataset (docs/FORMAT.md)\nformat: hocc-dataset\nversion: 1\nname: " << m.name
    << "\nscene_type: " << m.scene_type << "\nframe_rate_hz: " << m.frame_rate_hz
    << "\nimage_format: " << m.image_format << "\ngrid:\n  range_m: [" << g.min_m.x() << ", " << g.min_m.y() << ", "
    << g.min_m.z() << ", " << g.max_m.x() << ", " << g.max_m.y() << ", " << g.max_m.z() << "]\n  voxel_m: " << g.voxel_m
    << "\nclips: [";
  for (size_t i = 0; i < m.clips.size(); ++i) o << (i ? ", " : "") << m.clips[i];
  o << "]\nsplits:\n";
  for (const auto& [k, v] : m.splits) {
    o << "  " << k << ": [";
    for (size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
    o << "]\n";
  }
  if (!m.provenance_yaml.empty()) {
    o << "provenance:\n";
    std::istringstream lines(m.provenance_yaml);
    for (std::string line; std::getline(lines, line);) o << "  " << line << "\n";
  }
  return o.str();
}
}  // namespace

DatasetWriter::DatasetWriter(fs::path root, DatasetMeta meta, const fs::path& classes_yaml, const GridSpec& grid,
                             const Rig& rig)
    : root_(std::move(root)), grid_(grid), image_ext_(meta.image_format) {
  if (fs::exists(root_) && !fs::is_empty(root_))
    throw InputError(root_.string() + ": output folder exists and is not empty");
  fs::create_directories(root_);
  write_file_atomically(root_ / "classes.yaml", resolve_config_text(classes_yaml));
  write_file_atomically(root_ / "rig.yaml", rig.to_yaml());
  write_meta(meta);
}

void DatasetWriter::write_meta(const DatasetMeta& meta) const {
  write_file_atomically(root_ / "dataset.yaml", meta_yaml(meta, grid_));
}

void DatasetWriter::rewrite_meta(const fs::path& root, const DatasetMeta& meta, const GridSpec& grid) {
  if (!fs::exists(root / "dataset.yaml")) throw InputError(root.string() + ": not a dataset (no dataset.yaml)");
  write_file_atomically(root / "dataset.yaml", meta_yaml(meta, grid));
}

void DatasetWriter::write_clip(const ClipInfo& c) const {
  json j;
  j["name"] = c.name;
  j["scene"] = c.scene;
  j["frames"] = json::array();
  for (const auto& f : c.frames) {
    json fj;
    fj["id"] = f.id;
    fj["timestamp_s"] = f.timestamp_s;
    fj["T_world_from_ego"] = pose_json(f.T_world_from_ego);
    fj["T_world_from_ego_odom"] = pose_json(f.T_world_from_ego_odom);
    fj["T_ego_from_rig"] = pose_json(f.T_ego_from_rig);
    j["frames"].push_back(fj);
  }
  write_file_atomically(root_ / c.name / "clip.json", dump(j));
}

void DatasetWriter::write_lidar(const std::string& clip, const std::string& frame, const LidarSweep& s) const {
  write_pcd(root_ / clip / frame / "lidar.pcd", s);
}

void DatasetWriter::write_boxes(const std::string& clip, const std::string& frame,
                                const std::vector<Box>& boxes) const {
  json j;
  j["boxes"] = json::array();
  for (const auto& b : boxes) {
    json bj;
    bj["id"] = b.id;
    bj["class_id"] = b.class_id;
    bj["center_m"] = {b.center_m.x(), b.center_m.y(), b.center_m.z()};
    bj["size_m"] = {b.size_m.x(), b.size_m.y(), b.size_m.z()};
    bj["yaw_rad"] = b.yaw_rad;
    bj["special_posture"] = b.special_posture;
    j["boxes"].push_back(bj);
  }
  write_file_atomically(root_ / clip / frame / "boxes.json", dump(j));
}

void DatasetWriter::write_image(const std::string& clip, const std::string& frame, const std::string& camera,
                                const cv::Mat& bgr) const {
  const std::string& ext = image_ext_;
  std::vector<uint8_t> buf;
  std::vector<int> params;
  if (ext == "jpg") params = {cv::IMWRITE_JPEG_QUALITY, 92};
  else params = {cv::IMWRITE_PNG_COMPRESSION, 3};
  if (!cv::imencode("." + ext, bgr, buf, params))
    throw InputError("encoding image for " + clip + "/" + frame + " failed");
  write_file_atomically(root_ / clip / frame / (camera + "." + ext), std::string(buf.begin(), buf.end()));
}

std::vector<int> self_mask_png_params() {
  return {cv::IMWRITE_PNG_BILEVEL,     1, cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
          cv::IMWRITE_PNG_STRATEGY_RLE};
}

void DatasetWriter::write_self_mask(const std::string& clip, const std::string& frame, const std::string& camera,
                                    const cv::Mat& mask) const {
  if (mask.type() != CV_8UC1) throw std::logic_error("write_self_mask: expected a CV_8UC1 mask");
  std::vector<uint8_t> buf;
  if (!cv::imencode(".png", mask, buf, self_mask_png_params()))
    throw InputError("encoding the self-mask for " + clip + "/" + frame + " failed");
  write_file_atomically(root_ / clip / frame / "self_mask" / (camera + ".png"), std::string(buf.begin(), buf.end()));
}

}  // namespace hocc
