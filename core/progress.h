// Progress of long work (frames, steps): live on a terminal, quiet in logs.
//
// On a terminal (stderr is a tty and CI is unset) the line "label  done/total  rate/s  ETA" is
// redrawn at most 5 times per second. Otherwise nothing is printed until finish(), which writes one
// summary line ("label: 200 frames in 12.3 s (16.3/s)"). Output goes to stderr so that stdout
// stays clean for tables and paths.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace hocc {

class Progress {
 public:
  Progress(std::string label, size_t total, std::string unit = "frames");
  ~Progress();
  /// Marks `n` more units done.
  void advance(size_t n = 1);
  /// Prints the summary line (once); called by the destructor if not called before, unless the
  /// work is being abandoned by an exception (then the error is the one line the user gets).
  void finish();
  double elapsed_s() const;
  /// True when progress is drawn live (terminal and not CI).
  static bool interactive();

 private:
  std::string label_, unit_;
  size_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool live_, finished_ = false;
  int uncaught_at_start_;
  void draw();
};

}  // namespace hocc
