#include "metrics/evaluator.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/classset.h"
#include "core/stats.h"
#include "core/config.h"
#include "core/error.h"
#include "metrics/instances.h"

namespace hocc::metrics {

nlohmann::json num_or_null(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

RayPattern pattern_from_spec(const nlohmann::json& spec, const std::string& where) {
  if (spec.is_string()) {
    if (spec.get<std::string>() == "sparseocc") return RayPattern::sparseocc();
    throw InputError(
        where_what(where, "unknown ray pattern '" + spec.get<std::string>() + "' (expected sparseocc or a map)"));
  }
  const double d2r = 3.14159265358979323846 / 180.0;
  if (spec.contains("pitches_deg")) {
    std::vector<double> p, a;
    for (double x : spec.at("pitches_deg").get<std::vector<double>>()) p.push_back(x * d2r);
    for (double x : spec.at("azimuths_deg").get<std::vector<double>>()) a.push_back(x * d2r);
    return RayPattern::from_angles("angles", p, a);
  }
  if (spec.contains("elevations_deg")) {
    const double step = spec.at("azimuth_step_deg").get<double>();
    // At most 3600 azimuths: a smaller step is a typo that would cost minutes per frame.
    if (!(step >= 0.1 && step <= 360))
      throw InputError(where_what(where, "azimuth_step_deg must be in [0.1, 360], got " + std::to_string(step)));
    return RayPattern::lidar_beams("lidar_beams", spec.at("elevations_deg").get<std::vector<double>>(), step);
  }
  throw InputError(
      where_what(where, "ray pattern needs pitches_deg + azimuths_deg or elevations_deg + azimuth_step_deg"));
}

nlohmann::json yaml_to_json(const YAML::Node& n) {
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : n) a.push_back(yaml_to_json(e));
    return a;
  }
  if (n.IsMap()) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& kv : n) o[kv.first.as<std::string>()] = yaml_to_json(kv.second);
    return o;
  }
  const std::string s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (!s.empty() && end && *end == 0) return v;
  return s;
}

// RayPQ's thing classes, by name, as class ids in the order given. `fail(message)` throws the
// reader's own error (naming its file and key).
std::vector<int> thing_ids_of(const std::vector<std::string>& names, const std::vector<std::string>& class_names,
                              int free_id, const std::function<void(const std::string&)>& fail) {
  std::vector<int> ids;
  for (const std::string& name : names) {
    const auto it = std::find(class_names.begin(), class_names.end(), name);
    if (it == class_names.end()) fail("'" + name + "' is not a class name");
    const int id = int(it - class_names.begin());
    if (id == free_id) fail("the free class cannot be a thing class");
    if (std::find(ids.begin(), ids.end(), id) != ids.end()) fail("'" + name + "' is listed twice");
    ids.push_back(id);
  }
  return ids;
}

}  // namespace

std::string threshold_key(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", t);
  return b;
}

std::string DistanceBand::name() const { return threshold_key(min_m) + "-" + threshold_key(max_m) + "m"; }

// ---------------------------------------------------------------- config
MetricConfig MetricConfig::preset_named(const std::string& name) {
  const auto path = config_dir() / "metrics" / (name + ".yaml");
  if (!std::filesystem::exists(path))
    throw InputError("unknown metric preset '" + name + "' (no " + path.string() + ")");
  MetricConfig c = load(path);
  return c;
}

MetricConfig MetricConfig::load(const std::filesystem::path& yaml) {
  const ConfigNode root = ConfigNode::load_file(yaml);
  MetricConfig c;
  c.preset = root.get<std::string>("preset", yaml.stem().string());
  c.grid = GridSpec::from_config(root.child("grid"));
  if (root.yaml()["classes"] && root.yaml()["classes"].IsScalar()) {
    const ClassSet cs = ClassSet::builtin(root.get<std::string>("classes"));
    for (const auto& ci : cs.classes) c.class_names.push_back(ci.name);
    c.free_id = cs.free_id;
    c.evaluated.assign(cs.evaluated.begin(), cs.evaluated.end());
  } else {
    const ConfigNode cl = root.child("classes");
    c.class_names = cl.get<std::vector<std::string>>("names");
    c.free_id = cl.get<int>("free_id");
    if (cl.has("evaluated")) c.evaluated = cl.get<std::vector<int>>("evaluated");
    else
      for (int i = 0; i < int(c.class_names.size()); ++i)
        if (i != c.free_id) c.evaluated.push_back(i);
    cl.finish();
  }
  if (c.class_names.empty() || c.class_names.size() > 255) root.fail_key("classes", "needs 1..255 class names");
  if (c.free_id < 0 || c.free_id >= c.num_ids()) root.fail_key("classes", "free_id is not a class id");
  for (size_t i = 0; i < c.evaluated.size(); ++i) {
    const int e = c.evaluated[i];
    if (e < 0 || e >= c.num_ids()) root.fail_key("classes", "evaluated id " + std::to_string(e) + " is not a class id");
    // A repeated id would weigh its class twice in mIoU.
    if (std::find(c.evaluated.begin(), c.evaluated.begin() + long(i), e) != c.evaluated.begin() + long(i))
      root.fail_key("classes", "evaluated id " + std::to_string(e) + " is listed twice");
  }
  // Per-class keys of RESULT.json are the names: two classes of one name would collide.
  for (size_t i = 0; i < c.class_names.size(); ++i)
    if (std::find(c.class_names.begin(), c.class_names.begin() + long(i), c.class_names[i]) !=
        c.class_names.begin() + long(i))
      root.fail_key("classes", "class name '" + c.class_names[i] + "' is used twice");
  c.mask = mask_policy_from_string(root.get<std::string>("mask", "camera"), root.where("mask"));
  c.nan_rule = nan_rule_from_string(root.get<std::string>("nan_rule", "cvpr2023"), root.where("nan_rule"));
  if (root.has("rays")) {
    const ConfigNode r = root.child("rays");
    c.rays = r.get<bool>("enabled", true);
    if (r.has("pattern")) {
      c.pattern_spec = yaml_to_json(r.yaml()["pattern"]);
      // mark the key as read; its content is validated by pattern_from_spec
      if (r.yaml()["pattern"].IsScalar()) (void)r.get<std::string>("pattern");
      else (void)r.child("pattern");
      try {
        c.pattern = pattern_from_spec(c.pattern_spec, r.where("pattern"));
      } catch (const nlohmann::json::exception& e) {
        r.fail_key("pattern", std::string("malformed: ") + e.what());
      }
    }
    if (r.has("variants")) {
      c.ray_variants.clear();
      for (const auto& v : r.list("variants")) {
        RayVariant rv{v.get<std::string>("name"), v.get<std::vector<double>>("thresholds_m")};
        if (rv.thresholds_m.empty()) v.fail_key("thresholds_m", "needs at least one threshold");
        for (double t : rv.thresholds_m)
          if (!(t > 0)) v.fail_key("thresholds_m", "thresholds must be > 0");
        v.finish();
        for (const auto& other : c.ray_variants)  // the name is the key of the variant's figures in RESULT.json
          if (other.name == rv.name) v.fail_key("name", "ray variant '" + rv.name + "' is given twice");
        c.ray_variants.push_back(rv);
      }
      if (c.ray_variants.empty()) r.fail_key("variants", "needs at least one variant");
    }
    const std::string prec = r.get<std::string>("origin_precision", "float64");
    if (prec == "float64") c.origin_precision = OriginPrecision::kFloat64;
    else if (prec == "float32") c.origin_precision = OriginPrecision::kFloat32;
    else r.fail_key("origin_precision", "expected float64 or float32");
    c.origin_limit_m = r.get<double>("origin_limit_m", c.origin_limit_m);
    c.max_origins = static_cast<size_t>(r.get<int>("max_origins", int(c.max_origins)));
    if (r.has("things"))
      c.thing_ids = thing_ids_of(r.get<std::vector<std::string>>("things"), c.class_names, c.free_id,
                                 [&](const std::string& m) { r.fail_key("things", m); });
    if (r.has("fixed_origins")) {
      for (const auto& o : r.list("fixed_origins")) {
        const auto v = o.as<std::vector<double>>();
        if (v.size() != 3) r.fail_key("fixed_origins", "each origin needs [x, y, z]");
        c.fixed_origins.emplace_back(v[0], v[1], v[2]);
      }
    }
    r.finish();
  }
  if (root.has("bands_m")) {
    for (const auto& b : root.list("bands_m")) {
      const auto v = b.as<std::vector<double>>();
      if (v.size() != 2 || !(v[1] > v[0]) || v[0] < 0)
        root.fail_key("bands_m", "each band is [min, max) with 0 <= min < max");
      c.bands.push_back({v[0], v[1]});
    }
  }
  if (root.has("bootstrap")) {
    const ConfigNode b = root.child("bootstrap");
    c.bootstrap_resamples = b.get<int>("resamples", c.bootstrap_resamples);
    c.bootstrap_seed = b.get<uint64_t>("seed", c.bootstrap_seed);
    if (c.bootstrap_resamples < 0) b.fail_key("resamples", "must be >= 0");
    b.finish();
  }
  root.finish();
  return c;
}

nlohmann::json MetricConfig::to_json() const {
  nlohmann::json j;
  j["preset"] = preset;
  j["grid"] = {
      {"range_m", {grid.min_m.x(), grid.min_m.y(), grid.min_m.z(), grid.max_m.x(), grid.max_m.y(), grid.max_m.z()}},
      {"voxel_m", grid.voxel_m},
      {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
  j["classes"] = {{"names", class_names}, {"free_id", free_id}, {"evaluated", evaluated}};
  j["mask"] = to_string(mask);
  j["nan_rule"] = to_string(nan_rule);
  nlohmann::json vars = nlohmann::json::array();
  for (const auto& v : ray_variants) vars.push_back({{"name", v.name}, {"thresholds_m", v.thresholds_m}});
  nlohmann::json fo = nlohmann::json::array();
  for (const auto& o : fixed_origins) fo.push_back({o.x(), o.y(), o.z()});
  nlohmann::json things = nlohmann::json::array();
  for (int id : thing_ids) things.push_back(class_names.at(size_t(id)));
  j["rays"] = {{"enabled", rays},
               {"pattern", pattern_spec},
               {"num_directions", pattern.dirs.size()},
               {"variants", vars},
               {"origin_precision", origin_precision == OriginPrecision::kFloat64 ? "float64" : "float32"},
               {"origin_limit_m", origin_limit_m},
               {"max_origins", max_origins},
               {"fixed_origins", fo},
               {"things", things}};
  nlohmann::json bands_j = nlohmann::json::array();
  for (const auto& b : bands) bands_j.push_back({b.min_m, b.max_m});
  j["bands_m"] = bands_j;
  j["bootstrap"] = {{"resamples", bootstrap_resamples}, {"seed", bootstrap_seed}};
  return j;
}

MetricConfig MetricConfig::from_json(const nlohmann::json& j, const std::string& where) {
  try {
    MetricConfig c;
    c.preset = j.at("preset").get<std::string>();
    const auto r = j.at("grid").at("range_m").get<std::vector<double>>();
    c.grid = GridSpec::from_range({r.at(0), r.at(1), r.at(2)}, {r.at(3), r.at(4), r.at(5)},
                                  j.at("grid").at("voxel_m").get<double>(), where);
    c.class_names = j.at("classes").at("names").get<std::vector<std::string>>();
    c.free_id = j.at("classes").at("free_id").get<int>();
    c.evaluated = j.at("classes").at("evaluated").get<std::vector<int>>();
    c.mask = mask_policy_from_string(j.at("mask").get<std::string>(), where);
    c.nan_rule = nan_rule_from_string(j.at("nan_rule").get<std::string>(), where);
    const auto& rays = j.at("rays");
    c.rays = rays.at("enabled").get<bool>();
    c.pattern_spec = rays.at("pattern");
    c.pattern = pattern_from_spec(c.pattern_spec, where);
    c.ray_variants.clear();
    for (const auto& v : rays.at("variants"))
      c.ray_variants.push_back({v.at("name").get<std::string>(), v.at("thresholds_m").get<std::vector<double>>()});
    c.origin_precision = rays.at("origin_precision").get<std::string>() == "float32" ? OriginPrecision::kFloat32
                                                                                     : OriginPrecision::kFloat64;
    c.origin_limit_m = rays.at("origin_limit_m").get<double>();
    c.max_origins = rays.at("max_origins").get<size_t>();
    for (const auto& o : rays.at("fixed_origins"))
      c.fixed_origins.emplace_back(o.at(0).get<double>(), o.at(1).get<double>(), o.at(2).get<double>());
    c.thing_ids = thing_ids_of(rays.value("things", std::vector<std::string>{}), c.class_names, c.free_id,
                               [&](const std::string& m) { throw InputError(where_what(where, "rays.things: " + m)); });
    for (const auto& b : j.at("bands_m")) c.bands.push_back({b.at(0).get<double>(), b.at(1).get<double>()});
    c.bootstrap_resamples = j.at("bootstrap").at("resamples").get<int>();
    c.bootstrap_seed = j.at("bootstrap").at("seed").get<uint64_t>();
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where_what(where, std::string("malformed metric configuration: ") + e.what()));
  }
}

// ---------------------------------------------------------------- clip accumulators
void ClipAccumulators::merge(const ClipAccumulators& o) {
  frames += o.frames;
  confusion.merge(o.confusion);
  for (size_t i = 0; i < rays.size(); ++i) rays[i].merge(o.rays[i]);
  for (size_t i = 0; i < band_confusion.size(); ++i) band_confusion[i].merge(o.band_confusion[i]);
  for (size_t i = 0; i < band_rays.size(); ++i) band_rays[i].merge(o.band_rays[i]);
  if (o.ray_pq_frames > 0) ray_pq.merge(o.ray_pq);  // an empty tally may be unconfigured (older results)
  ray_pq_frames += o.ray_pq_frames;
}

nlohmann::json ClipAccumulators::to_json() const {
  nlohmann::json j;
  j["frames"] = frames;
  j["confusion"] = confusion.to_json();
  j["rays"] = nlohmann::json::array();
  for (const auto& r : rays) j["rays"].push_back(r.to_json());
  j["band_confusion"] = nlohmann::json::array();
  for (const auto& c : band_confusion) j["band_confusion"].push_back(c.to_json());
  j["band_rays"] = nlohmann::json::array();
  for (const auto& r : band_rays) j["band_rays"].push_back(r.to_json());
  if (ray_pq_frames > 0) {  // without instances the tally is empty: left out
    j["ray_pq"] = ray_pq.to_json();
    j["ray_pq_frames"] = ray_pq_frames;
  }
  return j;
}

ClipAccumulators ClipAccumulators::from_json(const nlohmann::json& j, const std::string& where) {
  try {
    ClipAccumulators a;
    a.frames = j.at("frames").get<uint64_t>();
    a.confusion = ConfusionAccumulator::from_json(j.at("confusion"), where);
    for (const auto& r : j.at("rays")) a.rays.push_back(RayTally::from_json(r, where));
    for (const auto& c : j.at("band_confusion")) a.band_confusion.push_back(ConfusionAccumulator::from_json(c, where));
    for (const auto& r : j.at("band_rays")) a.band_rays.push_back(RayTally::from_json(r, where));
    if (j.contains("ray_pq")) {  // none: no frame had instances (or a result from before RayPQ)
      a.ray_pq = RayPQTally::from_json(j.at("ray_pq"), where);
      a.ray_pq_frames = j.at("ray_pq_frames").get<uint64_t>();
    }
    return a;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where_what(where, std::string("malformed per-clip counts: ") + e.what()));
  }
}

// ---------------------------------------------------------------- evaluator
Evaluator::Evaluator(MetricConfig cfg) : cfg_(std::move(cfg)) {
  if (!cfg_.bands.empty()) {
    const GridSpec& g = cfg_.grid;
    voxel_band_.assign(g.num_voxels(), 255);
    for (int i = 0; i < g.dims.x(); ++i)
      for (int j = 0; j < g.dims.y(); ++j) {
        const Eigen::Vector3d c = g.center(i, j, 0);
        const double d = std::hypot(c.x(), c.y());
        uint8_t b = 255;
        for (size_t k = 0; k < cfg_.bands.size(); ++k)
          if (d >= cfg_.bands[k].min_m && d < cfg_.bands[k].max_m) {
            b = static_cast<uint8_t>(k);
            break;
          }
        for (int z = 0; z < g.dims.z(); ++z) voxel_band_[g.flat(i, j, z)] = b;
      }
  }
}

ClipAccumulators Evaluator::fresh() const {
  ClipAccumulators a;
  a.confusion = ConfusionAccumulator(cfg_.num_ids(), cfg_.free_id);
  if (cfg_.rays)
    for (const auto& v : cfg_.ray_variants) a.rays.emplace_back(cfg_.num_ids(), cfg_.free_id, v.thresholds_m);
  for (size_t b = 0; b < cfg_.bands.size(); ++b) {
    a.band_confusion.emplace_back(cfg_.num_ids(), cfg_.free_id);
    if (cfg_.rays) a.band_rays.emplace_back(cfg_.num_ids(), cfg_.free_id, cfg_.ray_variants.front().thresholds_m);
  }
  if (cfg_.rays)
    a.ray_pq = RayPQTally(cfg_.num_ids(), cfg_.free_id, cfg_.ray_variants.front().thresholds_m, cfg_.thing_ids);
  return a;
}

void Evaluator::add_frame(const FrameInput& f, int threads) {
  auto it = clips_.find(f.clip);
  if (it == clips_.end()) it = clips_.emplace(f.clip, fresh()).first;
  ClipAccumulators& a = it->second;
  const size_t n = cfg_.grid.num_voxels();
  a.confusion.update(f.gt, f.pred, f.mask_camera, f.mask_lidar, n, cfg_.mask);
  if (!cfg_.bands.empty()) {
    // band selection = policy mask AND band; run as "camera" policy on the combined mask
    std::vector<uint8_t> sel(n);
    for (size_t b = 0; b < cfg_.bands.size(); ++b) {
      for (size_t i = 0; i < n; ++i) {
        bool m = voxel_band_[i] == b;
        if (cfg_.mask == MaskPolicy::kCamera || cfg_.mask == MaskPolicy::kCameraAndLidar) m = m && f.mask_camera[i];
        if (cfg_.mask == MaskPolicy::kLidar || cfg_.mask == MaskPolicy::kCameraAndLidar) m = m && f.mask_lidar[i];
        sel[i] = m;
      }
      a.band_confusion[b].update(f.gt, f.pred, sel.data(), nullptr, n, MaskPolicy::kCamera);
    }
  }
  if (cfg_.rays) {
    if (f.origins.empty()) throw InputError(f.clip + "/" + f.frame + ": no ray origins for RayIoU");
    RayCastOptions opt;
    opt.origin_precision = cfg_.origin_precision;
    opt.threads = threads;
    std::vector<RayHit> hg, hp;
    cast_rays_pair(cfg_.grid, f.gt, f.pred, static_cast<uint8_t>(cfg_.free_id), f.origins, cfg_.pattern, opt, hg, hp);
    for (auto& t : a.rays) t.update(hg.data(), hp.data(), hg.size());
    if (!cfg_.bands.empty()) {
      const size_t nr = cfg_.pattern.dirs.size();
      std::vector<uint8_t> keep(hg.size());
      for (size_t b = 0; b < cfg_.bands.size(); ++b) {
        for (size_t k = 0; k < hg.size(); ++k) {
          const Eigen::Vector3d p =
              f.origins[k / nr] + cfg_.pattern.dirs[k % nr].cast<double>() * double(hg[k].depth_m);
          const double d = std::hypot(p.x(), p.y());
          keep[k] = d >= cfg_.bands[b].min_m && d < cfg_.bands[b].max_m;
        }
        a.band_rays[b].update(hg.data(), hp.data(), hg.size(), keep.data());
      }
    }
    if (f.inst_gt) {
      std::vector<int32_t> components;
      const int32_t* inst_pred = f.inst_pred;
      if (!inst_pred) {
        components = connected_instances(f.pred, cfg_.grid.dims, cfg_.thing_ids);
        inst_pred = components.data();
      }
      a.ray_pq.update(hg.data(), hp.data(), hg.size(), f.inst_gt, inst_pred);
      a.ray_pq_frames++;
    }
  }
  a.frames++;
}

namespace {

nlohmann::json by_name(const std::vector<double>& v, const std::vector<std::string>& names,
                       const std::vector<int>& ids) {
  nlohmann::json o = nlohmann::json::object();
  for (int c : ids) o[names[c]] = num_or_null(v[c]);
  return o;
}

std::vector<int> all_ids(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

// RayPQ is reported when every evaluated frame's ground truth had instances: a part of the frames
// would be a different metric under the same name.
bool has_ray_pq(const ClipAccumulators& total) {
  return !total.rays.empty() && total.frames > 0 && total.ray_pq_frames == total.frames;
}

void ray_summary(nlohmann::json& out, const std::string& name, const RayTally& t, const MetricConfig& c) {
  const auto r = t.compute(c.evaluated);
  out[name] = num_or_null(r.ray_iou);
  nlohmann::json per = nlohmann::json::object();
  for (size_t i = 0; i < r.thresholds.size(); ++i) {
    const std::string k = threshold_key(r.thresholds[i]);
    out[name + "@" + k] = num_or_null(r.ray_iou_at[i]);
    per[k] = by_name(r.iou[i], c.class_names, c.evaluated);
  }
  out[name + "_per_class"] = per;
}

}  // namespace

nlohmann::json Evaluator::result() const {
  ClipAccumulators total = fresh();
  for (const auto& [name, a] : clips_) total.merge(a);
  nlohmann::json j;
  j["format"] = "hocc-metrics-result/1";
  j["preset"] = cfg_.preset;
  j["config"] = cfg_.to_json();
  if (!shard_.empty()) j["shard"] = shard_;
  j["frames"] = {{"evaluated", total.frames},
                 {"skipped", skipped_.size()},
                 {"skipped_frames", skipped_},
                 {"clips", clips_.size()}};
  const auto cr = total.confusion.compute(cfg_.evaluated, cfg_.nan_rule);
  const auto ids = all_ids(cfg_.num_ids());
  j["mIoU"] = num_or_null(cr.miou);
  j["IoU"] = by_name(cr.iou, cfg_.class_names, ids);
  j["precision"] = by_name(cr.precision, cfg_.class_names, ids);
  j["recall"] = by_name(cr.recall, cfg_.class_names, ids);
  j["geometric_IoU"] = num_or_null(cr.geometric_iou);
  const auto other = total.confusion.compute(
      cfg_.evaluated, cfg_.nan_rule == NanRule::kCvpr2023 ? NanRule::kSparseOcc : NanRule::kCvpr2023);
  j[cfg_.nan_rule == NanRule::kCvpr2023 ? "mIoU_sparseocc_nan_rule" : "mIoU_cvpr2023_nan_rule"] =
      num_or_null(other.miou);
  if (cfg_.rays)
    for (size_t v = 0; v < cfg_.ray_variants.size(); ++v)
      ray_summary(j, cfg_.ray_variants[v].name, total.rays[v], cfg_);
  j["frames"]["with_instances"] = total.ray_pq_frames;
  const bool ray_pq = has_ray_pq(total);
  if (ray_pq) {
    const RayPQResult pq = total.ray_pq.compute(cfg_.evaluated);
    j["RayPQ"] = num_or_null(pq.ray_pq);
    nlohmann::json per = nlohmann::json::object();
    for (size_t t = 0; t < cfg_.ray_variants.front().thresholds_m.size(); ++t) {
      const std::string k = threshold_key(cfg_.ray_variants.front().thresholds_m[t]);
      j["RayPQ@" + k] = num_or_null(pq.ray_pq_at[t]);
      per[k] = by_name(pq.pq[t], cfg_.class_names, cfg_.evaluated);
    }
    j["RayPQ_per_class"] = per;
  }
  if (!cfg_.bands.empty()) {
    nlohmann::json bands = nlohmann::json::object();
    for (size_t b = 0; b < cfg_.bands.size(); ++b) {
      nlohmann::json o;
      const auto br = total.band_confusion[b].compute(cfg_.evaluated, cfg_.nan_rule);
      o["mIoU"] = num_or_null(br.miou);
      o["IoU"] = by_name(br.iou, cfg_.class_names, cfg_.evaluated);
      o["geometric_IoU"] = num_or_null(br.geometric_iou);
      if (cfg_.rays) ray_summary(o, cfg_.ray_variants.front().name, total.band_rays[b], cfg_);
      bands[cfg_.bands[b].name()] = o;
    }
    j["bands"] = bands;
  }
  // Bootstrap over clips: resample clips with replacement, sum their counts, recompute.
  {
    std::vector<const ClipAccumulators*> cl;
    for (const auto& [name, a] : clips_) cl.push_back(&a);
    nlohmann::json ci;
    ci["method"] = "percentile bootstrap over clips (per-clip counts resampled with replacement)";
    ci["resamples"] = cfg_.bootstrap_resamples;
    ci["seed"] = cfg_.bootstrap_seed;
    ci["clips"] = cl.size();
    if (cl.size() >= 2 && cfg_.bootstrap_resamples > 0) {
      std::mt19937_64 rng(cfg_.bootstrap_seed);
      std::vector<double> m, r, pq;
      for (int b = 0; b < cfg_.bootstrap_resamples; ++b) {
        ClipAccumulators s = fresh();
        for (size_t k = 0; k < cl.size(); ++k) s.merge(*cl[rng() % cl.size()]);
        m.push_back(s.confusion.compute(cfg_.evaluated, cfg_.nan_rule).miou);
        if (cfg_.rays) r.push_back(s.rays.front().compute(cfg_.evaluated).ray_iou);
        if (ray_pq) pq.push_back(s.ray_pq.compute(cfg_.evaluated).ray_pq);
      }
      ci["mIoU"] = {num_or_null(percentile(m, 0.025)), num_or_null(percentile(m, 0.975))};
      if (cfg_.rays)
        ci[cfg_.ray_variants.front().name] = {num_or_null(percentile(r, 0.025)), num_or_null(percentile(r, 0.975))};
      if (ray_pq) ci["RayPQ"] = {num_or_null(percentile(pq, 0.025)), num_or_null(percentile(pq, 0.975))};
    } else {
      ci["mIoU"] = nullptr;
      ci["note"] = "needs at least 2 clips";
    }
    j["ci95"] = ci;
  }
  nlohmann::json counts;
  counts["total"] = total.to_json();
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [name, a] : clips_) per[name] = a.to_json();
  counts["per_clip"] = per;
  j["counts"] = counts;
  return j;
}

Evaluator Evaluator::merge_results(const std::vector<nlohmann::json>& results, const std::vector<std::string>& where) {
  if (results.empty()) throw InputError("merge: no results given");
  MetricConfig cfg = MetricConfig::from_json(results[0].at("config"), where[0]);
  Evaluator e(cfg);
  // Shards must be disjoint parts of one evaluation: all i/N of one N, each once, every i present.
  // A full result (no shard) merges with nothing else. Otherwise frames would count twice or be
  // missing and the merged numbers would be silently wrong.
  if (results.size() > 1) {
    size_t n_all = 0;
    std::vector<int> seen;
    for (size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      if (!r.is_object() || !r.contains("shard") || !r["shard"].is_string())
        throw InputError(where_what(where[i], "not a shard (no `shard` i/N): a full result merges with nothing"));
      const auto [k, n] = parse_shard(r["shard"].get<std::string>());
      if (i == 0) n_all = n, seen.assign(n, 0);
      if (n != n_all)
        throw InputError(where_what(where[i], "shard " + r["shard"].get<std::string>() + " is not of the " +
                                                  std::to_string(n_all) + " shards of " + where[0]));
      if (seen[k]++) throw InputError(where_what(where[i], "shard " + r["shard"].get<std::string>() + " given twice"));
    }
    for (size_t k = 0; k < seen.size(); ++k)
      if (!seen[k])
        throw InputError("merge: shard " + std::to_string(k) + "/" + std::to_string(n_all) +
                         " is missing: the merged result would leave its frames out");
  }
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    if (!r.contains("format") || r["format"] != "hocc-metrics-result/1")
      throw InputError(where_what(where[i], "not a hocc metrics result (format key)"));
    if (r.at("config") != results[0].at("config"))
      throw InputError(
          where_what(where[i], "metric configuration differs from " + where[0] + "; results cannot be merged"));
    for (const auto& [clip, cj] : r.at("counts").at("per_clip").items()) {
      ClipAccumulators a = ClipAccumulators::from_json(cj, where[i] + ": counts.per_clip." + clip);
      auto it = e.clips_.find(clip);
      if (it == e.clips_.end()) e.clips_.emplace(clip, std::move(a));
      else it->second.merge(a);
    }
    for (const auto& s : r.at("frames").at("skipped_frames")) e.skipped_.push_back(s.get<std::string>());
  }
  return e;
}

std::pair<size_t, size_t> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 9 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !digits(s.substr(0, slash)) || !digits(s.substr(slash + 1)))
    throw InputError("--shard '" + s + "': expected i/N with 0 <= i < N");
  const size_t i = std::stoul(s.substr(0, slash)), n = std::stoul(s.substr(slash + 1));
  if (n == 0 || i >= n) throw InputError("--shard '" + s + "': expected i/N with 0 <= i < N");
  return {i, n};
}

nlohmann::json read_result_file(const std::filesystem::path& path, const std::string& what) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": " + what + " not found");
  const nlohmann::json j = parse_json(read_file(path), path.string());
  if (!j.is_object() || j.value("format", "") != "hocc-metrics-result/1")
    throw InputError(path.string() +
                     ": format: expected an `hocc eval` result (\"format\": \"hocc-metrics-result/1\")");
  return j;
}

std::string format_table(const nlohmann::json& r) {
  std::ostringstream o;
  auto f = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("   nan");
    char b[32];
    std::snprintf(b, sizeof b, "%6.2f", v.get<double>() * 100);
    return std::string(b);
  };
  const auto& cfg = r.at("config");
  std::vector<std::string> variants;
  std::vector<std::vector<std::string>> thr;
  for (const auto& v : cfg.at("rays").at("variants")) {
    if (!cfg.at("rays").at("enabled").get<bool>()) break;
    variants.push_back(v.at("name").get<std::string>());
    std::vector<std::string> t;
    for (double x : v.at("thresholds_m")) t.push_back(threshold_key(x));
    thr.push_back(t);
  }
  o << "preset " << r.at("preset").get<std::string>() << ", " << r.at("frames").at("evaluated") << " frames in "
    << r.at("frames").at("clips") << " clips (" << r.at("frames").at("skipped") << " skipped); values in %\n";
  o << std::left << std::setw(22) << "class"
    << "   IoU";
  for (size_t v = 0; v < variants.size(); ++v)
    for (const auto& t : thr[v]) o << std::setw(0) << "  " << std::setw(10) << (variants[v] + "@" + t).substr(0, 10);
  o << "\n";
  for (int c : cfg.at("classes").at("evaluated")) {
    const std::string name = cfg.at("classes").at("names")[c];
    o << std::left << std::setw(22) << name << f(r.at("IoU").at(name));
    for (size_t v = 0; v < variants.size(); ++v)
      for (const auto& t : thr[v]) o << "      " << f(r.at(variants[v] + "_per_class").at(t).at(name));
    o << "\n";
  }
  o << std::left << std::setw(22) << "MEAN" << f(r.at("mIoU"));
  for (size_t v = 0; v < variants.size(); ++v)
    for (const auto& t : thr[v]) o << "      " << f(r.at(variants[v] + "@" + t));
  o << "\n";
  o << "mIoU " << f(r.at("mIoU")) << "   geometric IoU " << f(r.at("geometric_IoU"));
  for (const auto& v : variants) o << "   " << v << " " << f(r.at(v));
  if (r.contains("RayPQ")) o << "   RayPQ " << f(r.at("RayPQ"));
  o << "\n";
  if (r.contains("bands"))
    for (const auto& [b, bj] : r.at("bands").items()) {
      o << "band " << std::setw(8) << b << " mIoU " << f(bj.at("mIoU"));
      if (!variants.empty()) o << "   " << variants[0] << " " << f(bj.at(variants[0]));
      o << "\n";
    }
  const auto& ci = r.at("ci95");
  if (ci.contains("mIoU") && !ci.at("mIoU").is_null())
    o << "95% CI (bootstrap over " << ci.at("clips") << " clips): mIoU [" << f(ci["mIoU"][0]) << "," << f(ci["mIoU"][1])
      << "]"
      << (variants.empty() ? ""
                           : "   " + variants[0] + " [" + f(ci[variants[0]][0]) + "," + f(ci[variants[0]][1]) + "]")
      << (ci.contains("RayPQ") ? "   RayPQ [" + f(ci["RayPQ"][0]) + "," + f(ci["RayPQ"][1]) + "]" : "") << "\n";
  return o.str();
}

}  // namespace hocc::metrics
