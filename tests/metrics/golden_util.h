// Helpers for the golden tests against tests/data/reference/metrics/<case>/ (README there).
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/npz.h"
#include "common/paths.h"

namespace hocc::test {

inline const std::filesystem::path& ref_dir() {
  static const std::filesystem::path p = std::filesystem::path(hocc::test::reference_dir()) / "metrics";
  return p;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

/// JSON number or null (NaN).
inline double num(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

/// Equal within 1e-9 relative (both NaN counts as equal).
inline bool close_rel(double a, double b, double rel = 1e-9) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= rel * std::max({1e-300, std::abs(a), std::abs(b)}) || a == b;
}

/// One sample s of a [S, X, Y, Z] uint8 array.
inline std::vector<uint8_t> sample_u8(const NpyArray& a, size_t s) {
  size_t per = 1;
  for (size_t k = 1; k < a.shape.size(); ++k) per *= a.shape[k];
  const uint8_t* d = a.data<uint8_t>();
  return std::vector<uint8_t>(d + s * per, d + (s + 1) * per);
}

/// The ray origins of sample s: the [T, 3] array "origins_<s>" (ego frame, metres).
inline std::vector<Eigen::Vector3d> origins_of(const Npz& in, size_t s) {
  const NpyArray& a = in.at("origins_" + std::to_string(s));
  const auto v = a.to_vector<double>();
  std::vector<Eigen::Vector3d> o;
  for (size_t t = 0; t < a.shape[0]; ++t) o.emplace_back(v[3 * t], v[3 * t + 1], v[3 * t + 2]);
  return o;
}

}  // namespace hocc::test
