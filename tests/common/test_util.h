// Helpers shared by the tests of every module (the include root tests/ is on each test's path).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/error.h"

namespace hocc::test {

/// The message of the InputError that f throws, or "(no error)" when it throws none (so that a
/// search for the expected words fails). Other exceptions propagate and fail the test.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// Writes `bytes` to `p` as they are (no atomic rename: a test's input, possibly malformed),
/// creating its folder.
inline void put(const std::filesystem::path& p, const std::string& bytes) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
}

/// A path of one test's own, <tmp>/hocc_<tag>_<pid> (the pid keeps parallel test processes
/// apart), removed first: a killed earlier run may have left it. It does not exist on return.
inline std::filesystem::path temp_dir(const std::string& tag) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("hocc_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p;
}

/// An empty folder at temp_dir(tag), removed again with the object.
struct TempDir {
  std::filesystem::path dir;
  explicit TempDir(const std::string& tag) : dir(temp_dir(tag)) { std::filesystem::create_directories(dir); }
  ~TempDir() {
    std::error_code ec;  // never throw from a destructor
    std::filesystem::remove_all(dir, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace hocc::test
