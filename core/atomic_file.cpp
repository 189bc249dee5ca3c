#include "core/atomic_file.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace hocc {

namespace {
fs::path temp_sibling(const fs::path& path) {
  return path.parent_path() / (path.filename().string() + ".tmp." + std::to_string(::getpid()));
}
}  // namespace

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = temp_sibling(path);
  try {
    write(tmp);
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomically(const fs::path& path, const std::string& bytes) {
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot open for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw InputError(path.string() + ": write failed");
  });
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

StagingDir::StagingDir(fs::path final_path, bool replace) : final_(std::move(final_path)), replace_(replace) {
  if (!replace_ && fs::exists(final_)) throw InputError(final_.string() + ": already exists");
  if (final_.has_parent_path()) fs::create_directories(final_.parent_path());
  staging_ = temp_sibling(final_.lexically_normal().string().back() == '/' ? final_.parent_path() : final_);
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

StagingDir::~StagingDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagingDir::commit() {
  if (fs::exists(final_)) {
    if (!replace_) throw InputError(final_.string() + ": already exists");
    fs::remove_all(final_);
  }
  fs::rename(staging_, final_);
  committed_ = true;
}

}  // namespace hocc
