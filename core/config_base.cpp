#include "core/config_base.h"

#include <algorithm>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace hocc {

std::string detail::yaml_error(const std::string& where, const YAML::Exception& e) {
  return where + ": invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg;
}

YAML::Node merge_config(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    out[k] = out[k] ? merge_config(out[k], it->second) : YAML::Clone(it->second);
  }
  return out;
}

namespace {

bool has_base(const YAML::Node& doc) { return doc.IsMap() && doc["base"]; }

YAML::Node load_yaml(const fs::path& p, const std::string& where) {
  if (!fs::exists(p)) throw InputError(where + ": base file '" + p.string() + "' not found");
  if (fs::is_directory(p)) throw InputError(where + ": base '" + p.string() + "' is a folder, not a config file");
  YAML::Node doc;
  try {
    doc = YAML::Load(read_file(p));
  } catch (const YAML::Exception& e) {
    throw InputError(detail::yaml_error(p.string(), e) + " (via base of " + where + ")");
  }
  detail::check_unique_keys(doc, p.string());
  return doc;
}

YAML::Node resolve(const YAML::Node& doc, const fs::path& file, std::vector<std::string>* seen,
                   std::vector<std::string>* chain) {
  if (!has_base(doc)) return doc;
  const YAML::Node b = doc["base"];
  if (!b.IsScalar() || b.Scalar().empty())
    throw InputError(file.string() + ": base: expected the name of a config file whose keys this one overrides");
  const fs::path base_path = file.parent_path() / b.Scalar();
  const std::string key = fs::weakly_canonical(base_path).string();
  if (std::find(seen->begin(), seen->end(), key) != seen->end())
    throw InputError(file.string() + ": base: '" + b.Scalar() + "' is already in this file's base chain (a cycle)");
  seen->push_back(key);
  if (chain) chain->push_back(base_path.lexically_normal().string());
  const YAML::Node base = resolve(load_yaml(base_path, file.string()), base_path, seen, chain);
  YAML::Node own = YAML::Clone(doc);
  own.remove("base");
  return merge_config(base, own);
}

}  // namespace

YAML::Node resolve_base(const YAML::Node& doc, const fs::path& file, std::vector<std::string>* chain) {
  std::vector<std::string> seen = {fs::weakly_canonical(file).string()};
  return resolve(doc, file, &seen, chain);
}

std::string resolve_config_text(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(path.string() + ": config file not found");
  const std::string text = read_file(path);
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(detail::yaml_error(path.string(), e));
  }
  detail::check_unique_keys(doc, path.string());  // before the merge reads its keys
  if (!has_base(doc)) return text;
  std::vector<std::string> chain;
  const YAML::Node merged = resolve_base(doc, path, &chain);
  // Names relative to the file's folder, so that the text (a cache key, dataset provenance) does
  // not depend on where the repository is or how the path was spelt.
  std::string names = path.filename().string();
  for (const auto& c : chain) names += " over " + fs::path(c).lexically_relative(path.parent_path()).string();
  YAML::Emitter em;
  em << merged;
  return "# " + names + " (base: merged by hocc)\n" + std::string(em.c_str()) + "\n";
}

}  // namespace hocc
