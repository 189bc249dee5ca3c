// Writing files so that a failure never leaves a partial output behind.
//
// Output goes to "<path>.tmp.<pid>" in the same folder and is renamed over <path> only once
// it is complete (rename is atomic on one file system). On an exception the temporary is removed.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <opencv2/core.hpp>

namespace hocc {

/// Calls write(tmp_path) and renames tmp_path to `path` when it returns; removes tmp_path when
/// it throws (and rethrows). Parent folders are created.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& tmp_path)>& write);

/// Throws InputError "<path>: is a folder; ..." when `path` cannot be a file's target. Called by
/// write_atomically, and by commands before long work whose result goes to `path`.
void check_file_target(const std::filesystem::path& path);

/// Writes `bytes` to `path` atomically. Throws InputError naming the path on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

/// Encodes a BGR (or grey) 8-bit image as PNG and writes it atomically. Throws InputError naming
/// the path when the image is empty or cannot be encoded.
void write_png(const std::filesystem::path& path, const cv::Mat& image);

/// Reads a whole file. Throws InputError naming the path when it is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

/// Removes, anywhere under `dir`, the temporaries "<name>.tmp.<pid>" (files or folders) of
/// processes of this machine that no longer run (killed mid-write: nothing else removes them).
/// Only for a folder that this process has locked (core/dir_lock.h), so that no live writer on
/// another machine shares it. Returns how many were removed.
size_t remove_stale_temporaries(const std::filesystem::path& dir);

/// A folder filled under a temporary name and renamed into place when commit() is called;
/// removed by the destructor otherwise. Used for outputs that are whole folders (datasets,
/// predictions, reports, renders) so that a failed run leaves nothing half-written.
///
/// commit() leaves a marker file `.hocc-output` naming `kind` in the folder. An existing
/// `final_path` is replaced only when it is an empty folder or a marked folder of the same kind, so
/// that `--out` naming a user's own folder (or another kind of output) is an error, never a
/// deletion; the check is made by the constructor, before any work.
class StagingDir {
 public:
  /// `kind`: what the folder holds ("dataset", "predictions", "report", "render"), a short word.
  StagingDir(std::filesystem::path final_path, std::string kind);
  ~StagingDir();
  StagingDir(const StagingDir&) = delete;
  StagingDir& operator=(const StagingDir&) = delete;
  const std::filesystem::path& path() const { return staging_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();

  static constexpr const char* kMarker = ".hocc-output";

 private:
  void check_replaceable() const;
  std::filesystem::path final_;
  std::filesystem::path staging_;
  std::string kind_;
  bool committed_ = false;
};

}  // namespace hocc
