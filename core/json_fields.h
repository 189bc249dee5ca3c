// Strict reading of JSON documents that hocc defines itself (the report manifest, docs/REPORT.md).
//
// The JSON counterpart of ConfigNode (core/config.h), for inputs that are JSON and whose free-form
// parts are passed on as JSON (a run's settings, the provenance): reading a field marks it as used
// and finish() throws for fields nobody read, so a misspelt field is an error instead of being
// silently ignored. Every error is an InputError "<where>: <what>", where names file and position
// (e.g. "m.json: runs[2] (fbocc)").
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace hocc {

/// Parses JSON text; any error of the parser (syntax, a number out of double's range) is an
/// InputError "<where>: invalid JSON: ...". The one JSON parse of the files hocc reads.
nlohmann::json parse_json(const std::string& text, const std::string& where);

/// Parses a JSON file. Errors: "<what>: <path>: file missing" and "<what>: <path>: invalid JSON: ...".
nlohmann::json read_json_file(const std::filesystem::path& path, const std::string& what);

/// The fields of one JSON object, read strictly. Holds a reference: `object` must outlive it.
class JsonFields {
 public:
  /// Throws "<where>: expected a JSON object" unless `object` is one.
  JsonFields(const nlohmann::json& object, std::string where);

  /// True when the field is present and not null (does not mark it as used).
  bool has(const std::string& key) const;
  /// A required field of any type (null included).
  const nlohmann::json& get(const std::string& key);
  /// A string field (a number is taken as its JSON text, e.g. a seed 0 as "0"); absent or null:
  /// `fallback`, or an error when there is none.
  std::string str(const std::string& key, const std::optional<std::string>& fallback = std::nullopt);
  /// An optional string field (same rules as str), std::nullopt when absent or null.
  std::optional<std::string> opt_str(const std::string& key);
  /// A finite number; absent or null: `fallback`.
  double num(const std::string& key, double fallback);
  /// A field of any type, nullptr when absent or null.
  const nlohmann::json* opt(const std::string& key);
  /// Marks a field as known without reading it (accepted and ignored).
  void skip(const std::string& key) { used_.insert(key); }
  /// Throws "<where>: unknown field '<key>'" for the first field that was never read.
  void finish() const;

  const std::string& where() const { return where_; }
  /// Changes the position named in later errors (e.g. once a run's name is known).
  void set_where(std::string where) { where_ = std::move(where); }

 private:
  const nlohmann::json& j_;
  std::string where_;
  std::set<std::string> used_;
};

}  // namespace hocc
