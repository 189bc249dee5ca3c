#include "core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace fs = std::filesystem;

namespace hocc {

namespace {
// "<name>.tmp.<pid>", the name shortened so that the whole stays within the 255 bytes a file name
// may have (a legal long --out must not fail for its temporary).
fs::path temp_sibling(const fs::path& path) {
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  std::string name = path.filename().string();
  if (name.size() + suffix.size() > 255) name.resize(255 - suffix.size());
  return path.parent_path() / (name + suffix);
}
}  // namespace

void check_file_target(const fs::path& path) {
  if (fs::is_directory(path)) throw InputError(path.string() + ": is a folder; name a file to write");
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  check_file_target(path);
  const fs::path tmp = temp_sibling(path);
  try {
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    write(tmp);
    fs::rename(tmp, path);
  } catch (const fs::filesystem_error& e) {  // read-only or full disk, a file where a folder must be
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError(path.string() + ": cannot write: " + e.code().message());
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
    errno = 0;  // streams keep no error code: the system call's errno says why (a full disk: ENOSPC)
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out)
      throw InputError(path.string() + ": write failed" + (errno ? std::string(": ") + std::strerror(errno) : ""));
  });
}

void write_png(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  if (image.empty() || !cv::imencode(".png", image, buf)) throw InputError(path.string() + ": could not encode PNG");
  write_file_atomically(path, std::string(buf.begin(), buf.end()));
}

std::string read_file(const fs::path& path) {
  // A folder opens as a file on Linux and then fails its first read, which `ss << rdbuf()` turns
  // into an empty result (found by libFuzzer through a config's `base: /`).
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string() + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read failed");
  return ss.str();
}

size_t remove_stale_temporaries(const fs::path& dir) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const size_t dot = name.rfind(".tmp.");
    if (dot == std::string::npos || dot + 5 == name.size()) continue;
    const std::string digits = name.substr(dot + 5);
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask)
    stale.push_back(it->path());
    if (it->is_directory()) it.disable_recursion_pending();
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
  return stale.size();
}

StagingDir::StagingDir(fs::path final_path, std::string kind) : final_(std::move(final_path)), kind_(std::move(kind)) {
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" names the folder out
  check_replaceable();
  staging_ = temp_sibling(final_);
  try {
    if (final_.has_parent_path()) fs::create_directories(final_.parent_path());
    fs::remove_all(staging_);
    fs::create_directories(staging_);
  } catch (const fs::filesystem_error& e) {  // a read-only disk, a file where a folder must be
    throw InputError(final_.string() + ": cannot create the output folder: " + e.code().message());
  }
}

StagingDir::~StagingDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagingDir::check_replaceable() const {
  if (!fs::exists(final_)) return;
  const std::string where = final_.string();
  if (!fs::is_directory(final_)) throw InputError(where + ": exists and is not a folder; name another output folder");
  if (fs::is_empty(final_)) return;
  const fs::path marker = final_ / kMarker;
  std::string kind;
  if (fs::is_regular_file(marker)) std::getline(std::ifstream(marker) >> std::ws, kind);
  if (kind != kind_)
    throw InputError(where + ": exists and is not a hocc " + kind_ + " folder (" +
                     (kind.empty() ? std::string("no ") + kMarker + " marker" : "it holds a " + kind) +
                     "); it is not replaced: remove it or name another output folder");
}

void StagingDir::commit() {
  write_file_atomically(staging_ / kMarker, kind_ + "\n");
  check_replaceable();  // it may have appeared while the work ran
  try {
    if (fs::exists(final_)) fs::remove_all(final_);
    fs::rename(staging_, final_);
  } catch (const fs::filesystem_error& e) {
    throw InputError(final_.string() + ": cannot put the output in place: " + e.code().message());
  }
  committed_ = true;
}

}  // namespace hocc
