// An exclusive lock on a folder, held for the life of the object: two `hocc run` in one out dir
// would run every stage twice and overwrite each other's outputs. The lock is flock(2) on
// DIR/.hocc-lock, so the kernel releases it when the holder exits, however it exits (no stale
// lock after kill -9), and children started by the holder do not inherit it.
#pragma once

#include <filesystem>
#include <string>

namespace hocc {

class DirLock {
 public:
  /// Locks `dir` (created if missing) or throws InputError "<dir>: in use by <holder>" naming
  /// the holder's description. `description` (e.g. "hocc run --config X, pid 123") is written into
  /// the lock file for that message.
  DirLock(const std::filesystem::path& dir, const std::string& description);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

  static constexpr const char* kFile = ".hocc-lock";

 private:
  int fd_ = -1;
};

}  // namespace hocc
