// Data configs, clips, frame simulation and dataset generation.
#include "data/sim/simulator.h"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.h"
#include "core/config_base.h"
#include "core/build_info.h"
#include "core/config.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"

namespace hocc::sim {

namespace fs = std::filesystem;

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Sub-seed `k` of a clip (independent streams for scene, walk, odometry, sensor noise). A clip's
/// seed depends on its split and its index within the split, never on the other split's size, so
/// a config with more train clips never trains on another config's validation clips.
uint64_t sub_seed(uint64_t seed, const DataConfig& cfg, int clip, int k) {
  const bool val = clip >= cfg.train_clips;
  const uint32_t in_split = uint32_t(val ? clip - cfg.train_clips : clip);
  std::seed_seq sq{uint32_t(seed), uint32_t(seed >> 32), in_split, uint32_t(val ? 0x76u : 0x74u), uint32_t(k), 0x68u};
  std::mt19937_64 r(sq);
  return r();
}

fs::path resolve(const ConfigNode& n, const std::string& key) {
  const fs::path p = n.get<std::string>(key);
  const fs::path full = p.is_absolute() ? p : config_dir() / p;
  if (!fs::exists(full))
    n.fail_key(key, "file not found: " + full.string() + " (paths are relative to " + config_dir().string() + ")");
  return full;
}
}  // namespace

std::string DataConfig::clip_name(int i) const {
  char buf[32];
  if (i < train_clips) std::snprintf(buf, sizeof buf, "train_%04d", i);
  else std::snprintf(buf, sizeof buf, "val_%04d", i - train_clips);
  return buf;
}

DataConfig DataConfig::load(const fs::path& path) { return parse(resolve_config_text(path), path.string()); }

DataConfig DataConfig::parse(const std::string& text, const std::string& source) {
  const ConfigNode n = ConfigNode::parse(text, source);
  if (!n.yaml().IsMap()) throw InputError(source + ": expected a map of data-config keys");
  DataConfig c;
  c.source = source;
  c.text = text;
  c.name = n.get<std::string>("name");
  c.scene_type = n.get<std::string>("scene_type");
  if (c.scene_type != "home" && c.scene_type != "industrial" && c.scene_type != "outdoor")
    n.fail_key("scene_type", "expected home, industrial or outdoor, got '" + c.scene_type + "'");
  c.rig_path = resolve(n, "rig");
  c.classes_path = resolve(n, "classes");
  {
    const ConfigNode g = n.child("grid");
    c.grid = GridSpec::from_config(g);
    g.finish();
  }
  if (n.has("images")) {
    const ConfigNode im = n.child("images");
    c.image_scale = im.get<double>("scale", 1.0);
    c.image_format = im.get<std::string>("format", "png");
    im.finish();
    if (!(c.image_scale > 0.02 && c.image_scale <= 2)) im.fail_key("scale", "expected a factor in (0.02, 2]");
    if (c.image_format != "png" && c.image_format != "jpg") im.fail_key("format", "expected png or jpg");
  }
  const long long seed = n.get<long long>("seed");
  if (seed < 0) n.fail_key("seed", "expected a non-negative integer");
  c.seed = static_cast<uint64_t>(seed);
  {
    const ConfigNode cl = n.child("clips");
    c.train_clips = cl.get<int>("train");
    c.val_clips = cl.get<int>("val", 0);
    c.frames_per_clip = cl.get<int>("frames");
    cl.finish();
    if (c.train_clips < 0 || c.train_clips > 10000) cl.fail_key("train", "expected a count in [0, 10000]");
    if (c.val_clips < 0 || c.val_clips > 10000) cl.fail_key("val", "expected a count in [0, 10000]");
    if (c.train_clips + c.val_clips < 1) cl.fail_key("train", "need at least one clip");
    if (c.frames_per_clip < 1 || c.frames_per_clip > 100000)
      cl.fail_key("frames", "expected a frame count in [1, 100000]");
  }
  const YAML::Node empty(YAML::NodeType::Map);
  auto sub = [&](const char* k) { return n.has(k) ? n.child(k) : ConfigNode(empty, source, k); };
  c.scene = SceneParams::from_config(sub("scene"), c.scene_type);
  c.walk = WalkParams::from_config(sub("walk"));
  c.traffic = TrafficParams::from_config(sub("traffic"));
  c.odometry = OdometryParams::from_config(sub("odometry"));
  c.camera = CameraSimParams::from_config(sub("camera"));
  c.lidar = LidarSimParams::from_config(sub("lidar"));
  c.ego_body = EgoBodyParams::from_config(sub("ego_body"));
  n.finish();
  // The walker's head sits at the ego origin: the floor must fall inside the grid.
  if (c.grid.min_m.z() > -c.walk.head_height_m + 0.05)
    n.fail_key("grid", "the grid's lowest layer (z = " + std::to_string(c.grid.min_m.z()) +
                           " m) does not reach the floor at -head_height_m (" + std::to_string(-c.walk.head_height_m) +
                           " m)");
  return c;
}

// ---------------------------------------------------------------- SimClip

SimClip::SimClip(const DataConfig& cfg, const ClassSet& classes, int index) : index_(index) {
  if (index < 0 || index >= cfg.num_clips())
    throw InputError(cfg.source + ": clip index " + std::to_string(index) + " out of range (" +
                     std::to_string(cfg.num_clips()) + " clips)");
  scene_ = generate_scene(cfg.scene, classes, sub_seed(cfg.seed, cfg, index, 0));
  FreeMap fm = FreeMap::build(scene_);
  // A carried box reaches ahead of the head: the walk keeps it off static geometry (its clearance
  // grows to the box's reach) and traffic keeps off it (a disc around it). Arms reaching forward
  // grow the walk's clearance alike.
  WalkParams walk_params = cfg.walk;
  TrafficParams traffic = cfg.traffic;
  double reach = traffic.ego_clearance_m;
  if (cfg.ego_body.enabled && cfg.ego_body.carry_box) {
    const EgoBodyParams& b = cfg.ego_body;
    const double gap = 0.05;
    traffic.carried_centre_m = {b.box_forward_m, 0};
    traffic.carried_radius_m = 0.5 * std::hypot(b.box_size_m.x(), b.box_size_m.y()) + gap;
    reach = std::max(reach, std::hypot(b.box_forward_m + 0.5 * b.box_size_m.x(), 0.5 * b.box_size_m.y()));
    walk_params.clearance_m = std::max(walk_params.clearance_m, reach + 0.1);  // the motion keeps clearance_m - 0.1
  } else if (cfg.ego_body.enabled && cfg.ego_body.reach) {                     // the hands reach ahead as a box would
    const EgoBodyParams& b = cfg.ego_body;
    reach = std::max(reach, std::hypot(reach_hands_forward_m(b), 0.5 * b.shoulder_width_m) + b.arm_radius_m);
    walk_params.clearance_m = std::max(walk_params.clearance_m, reach + 0.1);
  }
  // Standing, sitting and parked objects are obstacles of the walk: grown so that the walk's own
  // margin to blocked cells (clearance_m - 0.1, one cell of slack) leaves the ego's reach.
  block_stationary_objects(scene_, std::max(0.0, reach - (walk_params.clearance_m - 0.1) + 0.1), &fm);
  const double rate = 10.0;  // frames follow the LiDAR at 10 Hz (the rig's rate is checked by the writer)
  const double duration = cfg.frames_per_clip / rate;
  walk_ = Walk::simulate(fm, walk_params, duration, sub_seed(cfg.seed, cfg, index, 1));
  // Moving objects are re-timed on their paths so that none walks through the robot.
  keep_clear(&scene_, walk_, duration, traffic);
  const Transform T0 = walk_.T_scene_from_ego(0.0);
  T_world_from_scene_ = T0.inverse();
  std::vector<double> times;
  for (int f = 0; f < cfg.frames_per_clip; ++f) times.push_back(f / rate);
  const auto odo = odometry(walk_, times, T_world_from_scene_, cfg.odometry, sub_seed(cfg.seed, cfg, index, 2));
  for (int f = 0; f < cfg.frames_per_clip; ++f) {
    FrameInfo fi;
    char buf[16];
    std::snprintf(buf, sizeof buf, "%06d", f);
    fi.id = buf;
    fi.timestamp_s = times[f];
    fi.T_world_from_ego = T_world_from_scene_ * walk_.T_scene_from_ego(times[f]);
    fi.T_world_from_ego_odom = odo[f];
    fi.T_ego_from_rig = walk_.T_ego_from_rig(times[f]);
    frames_.push_back(fi);
  }
  noise_seed_ = sub_seed(cfg.seed, cfg, index, 3);
}

std::vector<Box> SimClip::boxes(int f) const {
  const double t = frame_time(f);
  return scene_.boxes(t, walk_.T_scene_from_ego(t).inverse());
}

SurfaceSamples SimClip::sample_frame(int f, double spacing, OutFrame out,
                                     const std::optional<Eigen::AlignedBox3d>& crop) const {
  const double t = frame_time(f);
  const Transform T_out_from_scene =
      out == OutFrame::kWorld ? T_world_from_scene_ : walk_.T_scene_from_ego(t).inverse();
  SurfaceSamples s;
  sample_surfaces(scene_.static_mesh, scene_.objects, spacing, T_out_from_scene, &s, crop);
  sample_surfaces(scene_.dynamic_mesh(t), scene_.objects, spacing, T_out_from_scene, &s, crop);
  return s;
}

// ---------------------------------------------------------------- provenance

namespace {
YAML::Node provenance_node(const fs::path& root) {
  const fs::path p = root / "dataset.yaml";
  YAML::Node y;
  try {
    y = YAML::Load(read_file(p));
  } catch (const YAML::Exception& e) {
    throw InputError(p.string() + ": cannot read: " + e.what());
  }
  const YAML::Node pr = y["provenance"];
  if (!pr || !pr["config_text"] || !pr["clip_index"])
    throw InputError(
        p.string() +
        ": provenance: no simulator record (config_text, clip_index); was this dataset made by hocc simulate?");
  return pr;
}
}  // namespace

void check_simulator_version(const fs::path& root, bool allow_mismatch) {
  const YAML::Node pr = provenance_node(root);
  const std::string made_by = pr["simulator_version"] ? pr["simulator_version"].as<std::string>() : "(not recorded)";
  if (made_by == simulator_version() || allow_mismatch) return;
  const std::string commit = pr["hocc_commit"] ? pr["hocc_commit"].as<std::string>() : "an unknown commit";
  throw InputError((root / "dataset.yaml").string() + ": provenance.simulator_version " + made_by + " (hocc " + commit +
                   ") is not this build's simulator (" + simulator_version() +
                   "): its scenes cannot be rebuilt exactly; re-simulate, or pass --allow-provenance-mismatch");
}

DataConfig config_from_provenance(const fs::path& root) {
  const YAML::Node pr = provenance_node(root);
  return DataConfig::parse(pr["config_text"].as<std::string>(),
                           (root / "dataset.yaml").string() + ": provenance.config_text");
}

int clip_index_from_provenance(const fs::path& root, const std::string& clip) {
  const YAML::Node pr = provenance_node(root);
  const YAML::Node i = pr["clip_index"][clip];
  if (!i) throw InputError((root / "dataset.yaml").string() + ": provenance.clip_index: no clip '" + clip + "'");
  return i.as<int>();
}

SimClip rebuild_clip(const fs::path& root, const std::string& clip) {
  const DataConfig cfg = config_from_provenance(root);
  const ClassSet cls = ClassSet::load(root / "classes.yaml");
  return SimClip(cfg, cls, clip_index_from_provenance(root, clip));
}

// ---------------------------------------------------------------- frames

Rig scaled_rig(const Rig& rig, double scale) {
  Rig r = rig;
  if (scale != 1.0)
    for (auto& c : r.cameras) {
      c.model = c.model.scaled(scale);
      c.model.validate("camera " + c.name + " scaled by " + std::to_string(scale));
    }
  return r;
}

FrameSimulator::FrameSimulator(const SimClip& clip, const Rig& rig, const DataConfig& config)
    : clip_(clip), rig_(rig), config_(config) {
  caster_.set_static(clip.scene().static_mesh);
  for (const auto& c : rig.cameras) tables_.push_back(RayTable::build(c.model));
}

FrameSimulator::Output FrameSimulator::frame(int f, SimStats* st) {
  const double t = clip_.frame_time(f);
  Output out;
  auto t0 = Clock::now();
  set_frame(f);
  if (st) st->dynamic_s += since(t0);
  RenderStats cam, lid;
  const Transform T_rig = clip_.T_scene_from_rig(t);
  const bool body = config_.ego_body.enabled;
  if (body) out.self_masks.resize(rig_.cameras.size());
  for (size_t i = 0; i < rig_.cameras.size(); ++i) {
    const auto& c = rig_.cameras[i];
    out.images.push_back(render_camera(caster_, clip_.scene(), c.model, tables_[i], T_rig * c.T_ego_from_cam,
                                       config_.camera, clip_.noise_seed() ^ (uint64_t(f) << 20) ^ (uint64_t(i) << 8),
                                       &cam, nullptr, body ? &out.self_masks[i] : nullptr));
  }
  const auto& L = rig_.lidar;
  out.sweep = simulate_lidar(
      caster_, clip_.scene(), L, [&](double dt) { return clip_.T_scene_from_rig(t + dt) * L.T_ego_from_lidar; },
      config_.lidar, lidar_seed(f), &lid);
  out.boxes = clip_.boxes(f);
  if (st) {
    st->camera_cast_s += cam.cast_s;
    st->camera_shade_s += cam.shade_s;
    st->lidar_cast_s += lid.cast_s;
    st->lidar_post_s += lid.shade_s;
    st->frames += 1;
  }
  return out;
}

void FrameSimulator::set_frame(int f) {
  if (f == dynamic_frame_) return;
  const double t = clip_.frame_time(f);
  caster_.set_dynamic(clip_.scene().dynamic_mesh(t));
  if (config_.ego_body.enabled) {
    // The body over the LiDAR sweep (columns are captured within half a period of the frame
    // time), posed from the true ego pose and gait at each key frame's time; the cameras see
    // the one at the frame time (the middle key frame).
    const double half = 0.5 / rig_.lidar.rate_hz;
    std::vector<Mesh> keys(kBodyKeyframes);
    for (int k = 0; k < kBodyKeyframes; ++k) {
      const double tk = t - half + 2 * half * k / (kBodyKeyframes - 1);
      keys[k].append(ego_body_mesh(config_.ego_body, clip_.walk().arm_swing(tk)), clip_.T_scene_from_ego(tk));
    }
    caster_.set_body(keys, -half, half);
  }
  dynamic_frame_ = f;
}

FrameSimulator::TrueRays FrameSimulator::true_camera_rays(int f) {
  set_frame(f);
  const double t = clip_.frame_time(f);
  const Transform T_ego_from_scene = clip_.T_scene_from_ego(t).inverse();
  const Transform T_rig = clip_.T_scene_from_rig(t);
  TrueRays out;
  for (size_t i = 0; i < rig_.cameras.size(); ++i) {
    const Transform T_scene_from_cam = T_rig * rig_.cameras[i].T_ego_from_cam;
    const Eigen::Matrix3f R = T_scene_from_cam.linear().cast<float>();
    const Eigen::Vector3f o = T_scene_from_cam.translation().cast<float>();
    std::vector<Eigen::Vector3f> os, ds;
    for (size_t k = 0; k < tables_[i].rays.size(); ++k) {
      if (!tables_[i].valid[k]) continue;
      os.push_back(o);
      ds.push_back((R * tables_[i].rays[k]).normalized());
    }
    std::vector<Hit> h(os.size());
    parallel_for(os.size(), 0, 4096, [&](size_t b, size_t e) {
      caster_.intersect(e - b, os.data() + b, ds.data() + b, 0.0f, 1000.0f, h.data() + b, true);
    });
    const Eigen::Matrix3f Re = T_ego_from_scene.linear().cast<float>();
    const Eigen::Vector3f oe = (T_ego_from_scene * o.cast<double>()).cast<float>();
    for (size_t k = 0; k < os.size(); ++k) {
      if (h[k].body) continue;
      out.origin.push_back(oe);
      out.dir.push_back(Re * ds[k]);
      out.t.push_back(h[k].hit() ? h[k].t : -1.0f);
    }
  }
  return out;
}

FrameSimulator::TrueRays FrameSimulator::true_lidar_rays(int f) {
  set_frame(f);
  const double t = clip_.frame_time(f);
  const auto& L = rig_.lidar;
  const LidarBeams lb = cast_lidar_beams(
      caster_, L, [&](double dt) { return clip_.T_scene_from_rig(t + dt) * L.T_ego_from_lidar; }, config_.lidar,
      lidar_seed(f));
  const Transform T_ego_from_scene = clip_.T_scene_from_ego(t).inverse();
  const Eigen::Matrix3f Re = T_ego_from_scene.linear().cast<float>();
  TrueRays out;
  for (size_t i = 0; i < lb.hit.size(); ++i) {
    const float r = lb.hit[i].t;
    if (lb.hit[i].body) continue;
    out.origin.push_back((T_ego_from_scene * lb.origin[i].cast<double>()).cast<float>());
    out.dir.push_back(Re * lb.dir[i]);
    out.t.push_back(r >= L.min_range_m && r <= L.max_range_m ? r : -1.0f);
  }
  return out;
}

// ---------------------------------------------------------------- dataset

SimStats simulate_dataset(const DataConfig& cfg, const fs::path& out) {
  const auto t_start = Clock::now();
  SimStats st;
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    throw InputError(out.string() + ": output folder exists and is not empty");
  const Rig rig0 = Rig::load(cfg.rig_path);
  if (std::abs(rig0.lidar.rate_hz - 10.0) > 1e-9)
    throw InputError(cfg.rig_path.string() + ": lidar.rate_hz: the simulator writes 10 Hz frames, got " +
                     std::to_string(rig0.lidar.rate_hz));
  const Rig rig = scaled_rig(rig0, cfg.image_scale);
  const ClassSet classes = ClassSet::load(cfg.classes_path);

  StagingDir stage(out, "dataset");
  DatasetMeta meta;
  meta.name = cfg.name;
  meta.scene_type = cfg.scene_type;
  meta.frame_rate_hz = 10.0;
  meta.image_format = cfg.image_format;
  DatasetWriter writer(stage.path(), meta, cfg.classes_path, cfg.grid, rig);

  Progress progress("simulate " + cfg.name, size_t(cfg.num_clips()) * cfg.frames_per_clip);
  for (int ci = 0; ci < cfg.num_clips(); ++ci) {
    auto ts = Clock::now();
    const SimClip clip(cfg, classes, ci);
    FrameSimulator sim(clip, rig, cfg);
    st.scene_s += since(ts);
    ClipInfo info;
    info.name = cfg.clip_name(ci);
    info.scene = clip.scene().description;
    info.frames = clip.frames();
    for (int f = 0; f < clip.num_frames(); ++f) {
      FrameSimulator::Output o = sim.frame(f, &st);
      auto tw = Clock::now();
      const std::string& fid = info.frames[f].id;
      parallel_for(rig.cameras.size(), 0, 1, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
          writer.write_image(info.name, fid, rig.cameras[i].name, o.images[i]);
          if (!o.self_masks.empty()) writer.write_self_mask(info.name, fid, rig.cameras[i].name, o.self_masks[i]);
        }
      });
      writer.write_lidar(info.name, fid, o.sweep);
      writer.write_boxes(info.name, fid, o.boxes);
      st.encode_write_s += since(tw);
      progress.advance();
    }
    writer.write_clip(info);
    meta.clips.push_back(info.name);
    meta.splits[ci < cfg.train_clips ? "train" : "val"].push_back(info.name);
  }
  writer.write_meta(meta);
  // Provenance (free-form map that Dataset::open accepts): enough to rebuild every clip.
  {
    YAML::Emitter e;
    e << YAML::BeginMap << YAML::Key << "provenance" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "generator" << YAML::Value << "hocc simulate";
    e << YAML::Key << "hocc_commit" << YAML::Value << hocc_commit();
    e << YAML::Key << "simulator_version" << YAML::Value << simulator_version();
    e << YAML::Key << "config_path" << YAML::Value << cfg.source;
    e << YAML::Key << "seed" << YAML::Value << cfg.seed;
    e << YAML::Key << "clip_index" << YAML::Value << YAML::BeginMap;
    for (int ci = 0; ci < cfg.num_clips(); ++ci) e << YAML::Key << cfg.clip_name(ci) << YAML::Value << ci;
    e << YAML::EndMap;
    e << YAML::Key << "config_text" << YAML::Value << YAML::Literal << cfg.text;
    e << YAML::EndMap << YAML::EndMap;
    const fs::path p = stage.path() / "dataset.yaml";
    write_file_atomically(p, read_file(p) + e.c_str() + "\n");
  }
  progress.finish();
  stage.commit();
  st.total_s = since(t_start);
  return st;
}

}  // namespace hocc::sim
