#include "core/json_fields.h"

#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"

namespace hocc {

using json = nlohmann::json;

json read_json_file(const std::filesystem::path& p, const std::string& what) {
  if (!std::filesystem::exists(p)) throw InputError(what + ": " + p.string() + ": file missing");
  if (std::filesystem::is_directory(p)) throw InputError(what + ": " + p.string() + ": is a folder, not a file");
  return parse_json(read_file(p), what + ": " + p.string());
}

json parse_json(const std::string& text, const std::string& where) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    throw InputError(where + ": invalid JSON: " + e.what());
  }
}

JsonFields::JsonFields(const json& object, std::string where) : j_(object), where_(std::move(where)) {
  if (!j_.is_object()) throw InputError(where_ + ": expected a JSON object");
}

bool JsonFields::has(const std::string& k) const { return j_.contains(k) && !j_.at(k).is_null(); }

const json& JsonFields::get(const std::string& k) {
  used_.insert(k);
  if (!j_.contains(k)) throw InputError(where_ + ": missing field '" + k + "'");
  return j_.at(k);
}

std::string JsonFields::str(const std::string& k, const std::optional<std::string>& fallback) {
  if (auto v = opt_str(k)) return *v;
  if (fallback) return *fallback;
  throw InputError(where_ + ": missing field '" + k + "'");
}

std::optional<std::string> JsonFields::opt_str(const std::string& k) {
  used_.insert(k);
  if (!has(k)) return std::nullopt;
  const json& v = j_.at(k);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return v.dump();
  throw InputError(where_ + ": field '" + k + "' must be a string");
}

double JsonFields::num(const std::string& k, double fallback) {
  used_.insert(k);
  if (!has(k)) return fallback;
  const json& v = j_.at(k);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InputError(where_ + ": field '" + k + "' must be a finite number");
  return v.get<double>();
}

const json* JsonFields::opt(const std::string& k) {
  used_.insert(k);
  return has(k) ? &j_.at(k) : nullptr;
}

void JsonFields::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!used_.count(it.key())) throw InputError(where_ + ": unknown field '" + it.key() + "'");
}

}  // namespace hocc
