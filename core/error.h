// Errors that hocc reports to its user.
//
// Every error that comes from bad input (a file, a config key, a frame of a dataset) is an
// InputError: its message says what was wrong, where (file, key path, clip, frame, field) and,
// where it helps, what was expected. The CLI prints the message on one line and exits with
// status 2 (kExitInputError). Programming errors stay std::logic_error and the like.
#pragma once

#include <stdexcept>
#include <string>

namespace hocc {

/// Exit status of the `hocc` CLI for bad input (config, files, data).
inline constexpr int kExitInputError = 2;

/// Bad input: a missing or malformed file, an invalid config value, inconsistent data.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// Builds "where: what" messages consistently (where = file, file:key.path, clip/frame ...).
inline std::string where_what(const std::string& where, const std::string& what) {
  return where.empty() ? what : where + ": " + what;
}

}  // namespace hocc
