// Rig-coverage tables from coverage.json.
#include "render/rig_tables.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"

using json = nlohmann::json;

namespace hocc::render {

namespace {

const json& field(const json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + ": " + key + ": missing");
  return j[key];
}

double number(const json& j, const std::string& key, const std::string& where) {
  const json& v = field(j, key, where);
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw InputError(where + ": " + key + ": expected a number");
  return v.get<double>();
}

const json& list(const json& j, const std::string& key, const std::string& where) {
  const json& v = field(j, key, where);
  if (!v.is_array()) throw InputError(where + ": " + key + ": expected a list");
  return v;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

TableCell pct(double f) { return {fixed(100 * f, 2), 100 * f}; }
TableCell metres(double v) { return {fixed(v, 2), v}; }

}  // namespace

Table rig_coverage_table(const json& coverage, const std::string& where) {
  const json& rigs = list(coverage, "rigs", where);
  Table t;
  t.id = "rig_coverage";
  t.title = "Rig coverage";
  t.caption =
      "in %: grid voxels seen, floor cells (one voxel square) seen within each radius of the point below the "
      "head; nearest floor seen, horizontal m; lost = seen without the body, not with it (docs/RIG.md).";
  t.header = {"rig", "pose", "grid cameras", "grid >= 2 cameras", "grid LiDAR", "grid both"};
  std::vector<double> radii;
  if (!rigs.empty()) {
    const json& poses = list(rigs[0], "poses", where + ": rigs[0]");
    if (poses.empty()) throw InputError(where + ": rigs[0]: poses: empty");
    const std::string w = where + ": rigs[0].poses[0]";
    for (const json& d : list(poses[0], "floor", w)) radii.push_back(number(d, "radius_m", w + ".floor"));
  }
  for (double r : radii) {
    t.header.push_back("floor <= " + fixed(r, 1) + " m cameras");
    t.header.push_back("floor <= " + fixed(r, 1) + " m LiDAR");
  }
  t.header.insert(t.header.end(), {"nearest floor cameras", "nearest floor LiDAR", "grid lost to body (cameras)",
                                   "most body pixels (camera)", "beams on body"});
  t.best.assign(t.header.size(), 0);
  for (size_t i = 0; i < rigs.size(); ++i) {
    const std::string wr = where + ": rigs[" + std::to_string(i) + "]";
    const std::string rig = field(rigs[i], "rig", wr).get<std::string>();
    const json& poses = list(rigs[i], "poses", wr);
    for (size_t k = 0; k < poses.size(); ++k) {
      const std::string w = wr + ".poses[" + std::to_string(k) + "]";
      const json& p = poses[k];
      const json& g = field(p, "grid", w);
      std::vector<TableCell> row{{rig},
                                 {field(p, "pose", w).get<std::string>()},
                                 pct(number(g, "camera", w + ".grid")),
                                 pct(number(g, "camera2", w + ".grid")),
                                 pct(number(g, "lidar", w + ".grid")),
                                 pct(number(g, "both", w + ".grid"))};
      const json& floor = list(p, "floor", w);
      if (floor.size() != radii.size())
        throw InputError(w + ": floor: expected " + std::to_string(radii.size()) + " radii");
      for (const json& d : floor) {
        row.push_back(pct(number(d, "camera", w + ".floor")));
        row.push_back(pct(number(d, "lidar", w + ".floor")));
      }
      double body = 0;
      std::string worst;
      for (const json& c : list(p, "cameras", w)) {
        const double b = number(c, "body_pixels", w + ".cameras");
        if (b > body) body = b, worst = field(c, "name", w + ".cameras").get<std::string>();
      }
      row.push_back(metres(number(p, "camera_floor_min_m", w)));
      row.push_back(metres(number(p, "lidar_floor_min_m", w)));
      row.push_back(pct(number(g, "lost_camera", w + ".grid")));
      row.push_back({fixed(100 * body, 2) + (worst.empty() ? "" : " (" + worst + ")"), 100 * body});
      row.push_back(pct(number(p, "lidar_beams_on_body", w)));
      t.rows.push_back(row);
    }
  }
  return t;
}

Table rig_overlaps_table(const json& coverage, const std::string& where) {
  Table t;
  t.id = "rig_overlaps";
  t.title = "Overlap of neighbouring cameras";
  t.caption =
      "at infinity: azimuth both image at the horizon (deg), share of a's image that b also images (%), "
      "pixels of a's centre row (native size) that b also images.";
  t.header = {"rig", "a", "b", "horizon (deg)", "share of a (%)", "centre row (px)"};
  t.best.assign(t.header.size(), 0);
  const json& rigs = list(coverage, "rigs", where);
  for (size_t i = 0; i < rigs.size(); ++i) {
    const std::string wr = where + ": rigs[" + std::to_string(i) + "]";
    const std::string rig = field(rigs[i], "rig", wr).get<std::string>();
    for (const json& o : list(rigs[i], "overlaps", wr)) {
      const std::string w = wr + ".overlaps";
      const double px = number(o, "center_row_px", w), deg = number(o, "horizon_deg", w);
      t.rows.push_back({{field(o, "a", w).get<std::string>()},
                        {field(o, "b", w).get<std::string>()},
                        {fixed(deg, 1), deg},
                        pct(number(o, "share_a", w)),
                        {fixed(px, 0), px}});
      t.rows.back().insert(t.rows.back().begin(), TableCell{rig});
    }
  }
  return t;
}

}  // namespace hocc::render
