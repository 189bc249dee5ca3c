#include "core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace hocc {

bool Progress::interactive() {
  static const bool v = ::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr;
  return v;
}

Progress::Progress(std::string label, size_t total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      live_(interactive()),
      uncaught_at_start_(std::uncaught_exceptions()) {}

Progress::~Progress() {
  if (std::uncaught_exceptions() > uncaught_at_start_) {
    if (live_ && !finished_) std::fprintf(stderr, "\r\033[K");  // the error line starts clean
    finished_ = true;
    return;
  }
  finish();
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::advance(size_t n) {
  done_ += n;
  if (!live_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done_ < total_ && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  draw();
}

void Progress::draw() {
  const double t = elapsed_s();
  const double rate = t > 0 ? done_ / t : 0.0;
  const double eta = rate > 0 && total_ > done_ ? (total_ - done_) / rate : 0.0;
  std::fprintf(stderr, "\r%s  %zu/%zu %s  %.1f/s  ETA %.0f s   ", label_.c_str(), done_, total_, unit_.c_str(), rate,
               eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  const double t = elapsed_s();
  if (live_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s: %zu %s in %.1f s (%.1f/s)\n", label_.c_str(), done_, unit_.c_str(), t,
               t > 0 ? done_ / t : 0.0);
}

}  // namespace hocc
