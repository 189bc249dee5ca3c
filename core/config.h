// Strict YAML config reading.
//
// A ConfigNode is a YAML node plus where it came from (file and key path, e.g.
// "configs/rig/humanoid_head.yaml: cameras[2].intrinsics.fx"). Reading a key marks it as used;
// finish() throws when the node holds keys that were never read, so a misspelt key is an error
// instead of being silently ignored. Every error is an InputError naming file, key path and what
// was expected; the CLI turns it into exit status 2.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace hocc {

class ConfigNode {
 public:
  /// Loads a YAML file; a missing file or a YAML syntax error is an InputError naming the file.
  /// A top-level `base:` key is resolved first (core/config_base.h); errors then name the bases.
  static ConfigNode load_file(const std::filesystem::path& path);
  /// Parses YAML text; `source` names it in errors, and a `base:` key in the text is taken
  /// relative to `source`'s folder.
  static ConfigNode parse(const std::string& text, const std::string& source);

  ConfigNode(YAML::Node node, std::string file, std::string path);

  bool has(const std::string& key) const;
  /// Child map or list node (required).
  ConfigNode child(const std::string& key) const;
  /// Elements of a required list.
  std::vector<ConfigNode> list(const std::string& key) const;
  /// This node's own elements when it is a list.
  std::vector<ConfigNode> elements() const;
  /// Keys of a map node, in file order.
  std::vector<std::string> keys() const;

  template <typename T>
  T get(const std::string& key) const;
  template <typename T>
  T get(const std::string& key, const T& fallback) const {
    return has(key) ? get<T>(key) : fallback;
  }
  /// This node's own scalar value as T.
  template <typename T>
  T as() const;

  /// Throws for every key of this map node that no reader asked for.
  void finish() const;
  /// Error at this node ("file: path: what").
  [[noreturn]] void fail(const std::string& what) const;
  /// Error at a key of this node.
  [[noreturn]] void fail_key(const std::string& key, const std::string& what) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  std::string where(const std::string& key = "") const;
  const YAML::Node& yaml() const { return node_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
  YAML::Node lookup(const std::string& key) const;
};

namespace detail {
std::string yaml_type_name(const YAML::Node& n);
/// Throws InputError "<file>: <path>: key '<k>' is given twice" for a map anywhere in `doc` that
/// repeats a key (yaml-cpp keeps both and `node[key]` would silently take the first), and one
/// naming the map for a key that is a list or a map instead of a name.
void check_unique_keys(const YAML::Node& doc, const std::string& file, const std::string& path = "");
}  // namespace detail

template <typename T>
T ConfigNode::as() const {
  try {
    if (!node_.IsScalar() && !node_.IsSequence()) throw YAML::Exception(YAML::Mark(), "");
    return node_.as<T>();
  } catch (const YAML::Exception&) {
    fail("expected a value of the right type, got " + detail::yaml_type_name(node_) +
         (node_.IsScalar() ? " '" + node_.Scalar() + "'" : ""));
  }
}

template <typename T>
T ConfigNode::get(const std::string& key) const {
  YAML::Node n = lookup(key);
  if (!n) fail_key(key, "required key is missing");
  return ConfigNode(n, file_, path_.empty() ? key : path_ + "." + key).template as<T>();
}

}  // namespace hocc
