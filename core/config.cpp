#include "core/config.h"
#include "core/names.h"

#include <set>

#include "core/atomic_file.h"
#include "core/config_base.h"

namespace hocc {

namespace detail {
std::string yaml_type_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "scalar";
    case YAML::NodeType::Sequence: return "list";
    case YAML::NodeType::Map: return "map";
    default: return "nothing";
  }
}
void check_unique_keys(const YAML::Node& n, const std::string& file, const std::string& path) {
  if (n.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : n) {
      // A key must be a name: a list or map as a key (`[a]: 1`, `? {b: 2}`) would fail later
      // inside yaml-cpp's conversion, as a bug rather than an error naming the file.
      if (!kv.first.IsScalar())
        throw InputError(file + ": " + (path.empty() ? std::string("top level") : path) + ": a key that is a " +
                         yaml_type_name(kv.first) + " (keys are names)");
      const std::string k = kv.first.Scalar();
      const std::string here = path.empty() ? k : path + "." + k;
      if (!keys.insert(k).second) throw InputError(file + ": " + here + ": key given twice");
      check_unique_keys(kv.second, file, here);
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) check_unique_keys(n[i], file, path + "[" + std::to_string(i) + "]");
  }
}
}  // namespace detail

namespace {

// The document with its `base:` chain merged in (core/config_base.h); errors then name the bases.
ConfigNode with_bases(const YAML::Node& doc, const std::string& file) {
  std::vector<std::string> chain;
  YAML::Node merged = resolve_base(doc, file, &chain);
  std::string name = file;
  for (const auto& c : chain) name += (c == chain.front() ? " (base " : ", its base ") + c;
  if (!chain.empty()) name += ")";
  return ConfigNode(std::move(merged), name, "");
}

}  // namespace

ConfigNode ConfigNode::load_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": config file not found");
  return parse(read_file(path), path.string());
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(detail::yaml_error(source, e));
  }
  detail::check_unique_keys(doc, source);
  return with_bases(doc, source);
}

ConfigNode::ConfigNode(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {}

std::string ConfigNode::where(const std::string& key) const {
  std::string p = path_;
  if (!key.empty()) p = p.empty() ? key : p + "." + key;
  return p.empty() ? file_ : file_ + ": " + p;
}

void ConfigNode::fail(const std::string& what) const { throw InputError(where() + ": " + what); }

void ConfigNode::fail_key(const std::string& key, const std::string& what) const {
  throw InputError(where(key) + ": " + what);
}

YAML::Node ConfigNode::lookup(const std::string& key) const {
  if (!node_.IsMap()) {
    if (!node_ || node_.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
    fail("expected a map, got " + detail::yaml_type_name(node_));
  }
  used_->insert(key);
  YAML::Node n = node_[key];
  return n;
}

bool ConfigNode::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  used_->insert(key);
  return static_cast<bool>(node_[key]) && !node_[key].IsNull();
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node n = lookup(key);
  if (!n) fail_key(key, "required section is missing");
  return ConfigNode(n, file_, path_.empty() ? key : path_ + "." + key);
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!node_.IsSequence()) fail("expected a list, got " + detail::yaml_type_name(node_));
  std::vector<ConfigNode> out;
  for (size_t i = 0; i < node_.size(); ++i) out.emplace_back(node_[i], file_, path_ + "[" + std::to_string(i) + "]");
  return out;
}

std::vector<ConfigNode> ConfigNode::list(const std::string& key) const { return child(key).elements(); }

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void ConfigNode::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (used_->count(k)) continue;
    const std::string near = closest_name(k, std::vector<std::string>(used_->begin(), used_->end()));
    fail_key(k, "unknown key (" + (near.empty() ? std::string("check its spelling") : "did you mean '" + near + "'?") +
                    "; unknown keys are errors)");
  }
}

}  // namespace hocc
