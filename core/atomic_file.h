// Writing files so that a failure never leaves a partial output behind.
//
// Output goes to "<path>.tmp.<pid>" in the same folder and is renamed over <path> only once
// it is complete (rename is atomic on one file system). On an exception the temporary is removed.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace hocc {

/// Calls write(tmp_path) and renames tmp_path to `path` when it returns; removes tmp_path when
/// it throws (and rethrows). Parent folders are created.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write);

/// Writes `bytes` to `path` atomically. Throws InputError naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// Reads a whole file. Throws InputError naming the path when it is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

/// A folder filled under a temporary name and renamed into place when commit() is called;
/// removed by the destructor otherwise. Used for outputs that are whole folders (datasets,
/// reports) so that a failed run leaves nothing half-written.
class StagingDir {
 public:
  /// `final_path` must not exist yet unless `replace` is true (then it is replaced on commit).
  explicit StagingDir(std::filesystem::path final_path, bool replace = true);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool replace_;
  bool committed_ = false;
};

}  // namespace hocc
