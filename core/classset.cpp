#include "core/classset.h"

#include <algorithm>
#include <cstdlib>

#include "core/config.h"

#ifndef HOCC_SOURCE_DIR
#define HOCC_SOURCE_DIR "."
#endif

namespace hocc {

std::filesystem::path config_dir() {
  if (const char* d = std::getenv("HOCC_CONFIG_DIR")) return d;
  return std::filesystem::path(HOCC_SOURCE_DIR) / "configs";
}

const std::string& ClassSet::name_of(int id) const {
  static const std::string kUnknown = "?";
  static const std::string kIgnore = "ignore";
  if (id == ignore_id) return kIgnore;
  if (id < 0 || id >= num_ids()) return kUnknown;
  return classes[id].name;
}

uint8_t ClassSet::id_of(const std::string& n) const {
  for (const auto& c : classes)
    if (c.name == n) return c.id;
  throw InputError("class set '" + name + "': no class named '" + n + "'");
}

bool ClassSet::is_dynamic(int id) const { return std::find(dynamic.begin(), dynamic.end(), id) != dynamic.end(); }
bool ClassSet::is_evaluated(int id) const {
  return std::find(evaluated.begin(), evaluated.end(), id) != evaluated.end();
}

ClassSet ClassSet::from_config(const ConfigNode& node) {
  ClassSet cs;
  cs.name = node.get<std::string>("name");
  cs.free_id = static_cast<uint8_t>(node.get<int>("free_id"));
  const int ignore = node.get<int>("ignore_id", 255);
  if (ignore < 0 || ignore > 255) node.fail_key("ignore_id", "expected an id in 0..255");
  if (ignore == kEgoBodyLabel)
    node.fail_key("ignore_id", "254 is reserved for LiDAR returns from the robot's own body");
  cs.ignore_id = static_cast<uint8_t>(ignore);
  for (const auto& c : node.list("classes")) {
    ClassInfo ci;
    const int id = c.get<int>("id");
    if (id < 0 || id >= kEgoBodyLabel)
      c.fail_key("id", "expected an id in 0..253 (254 is reserved for the robot's own body)");
    ci.id = static_cast<uint8_t>(id);
    ci.name = c.get<std::string>("name");
    const auto col = c.get<std::vector<int>>("color", {128, 128, 128});
    if (col.size() != 3) c.fail_key("color", "expected [r, g, b] in 0..255");
    for (int k = 0; k < 3; ++k) ci.color[k] = static_cast<uint8_t>(std::clamp(col[k], 0, 255));
    c.finish();
    cs.classes.push_back(ci);
  }
  std::sort(cs.classes.begin(), cs.classes.end(), [](const ClassInfo& a, const ClassInfo& b) { return a.id < b.id; });
  for (size_t i = 0; i < cs.classes.size(); ++i)
    if (cs.classes[i].id != i)
      node.fail_key("classes", "ids must be 0..N-1 without gaps or repeats (id " + std::to_string(i) + " is " +
                                   (cs.classes[i].id > i ? "missing" : "repeated") + ")");
  if (cs.free_id >= cs.classes.size()) node.fail_key("free_id", "is not one of the class ids");
  auto read_ids = [&](const std::string& key, std::vector<uint8_t>& out) {
    for (int id : node.get<std::vector<int>>(key)) {
      if (id < 0 || id >= cs.num_ids()) node.fail_key(key, "id " + std::to_string(id) + " is not a class id");
      out.push_back(static_cast<uint8_t>(id));
    }
  };
  if (node.has("evaluated")) {
    read_ids("evaluated", cs.evaluated);
  } else {
    for (const auto& c : cs.classes)
      if (c.id != cs.free_id) cs.evaluated.push_back(c.id);
  }
  if (node.has("dynamic")) read_ids("dynamic", cs.dynamic);
  node.finish();
  return cs;
}

ClassSet ClassSet::load(const std::filesystem::path& p) { return from_config(ConfigNode::load_file(p)); }

ClassSet ClassSet::builtin(const std::string& n) {
  const auto p = config_dir() / "classes" / (n + ".yaml");
  if (!std::filesystem::exists(p))
    throw InputError("class set '" + n + "': no file " + p.string() +
                     " (built-in sets: home, industrial, outdoor, occ3d)");
  return load(p);
}

}  // namespace hocc
