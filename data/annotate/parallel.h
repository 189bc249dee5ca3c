// Small thread helpers of the annotation pipeline (std::thread; no extra dependency).
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace hocc::annotate {

/// `requested` if > 0, else the number of cores.
inline int num_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 2 : int(hw);
}

// Runs fn(i, thread) for i in [0, n) on `threads` workers; rethrows the first exception.
template <class Fn>
inline void parallel_for(size_t n, int threads, Fn fn) {
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex m;
  auto worker = [&](int t) {
    while (!stop) {
      const size_t i = next++;
      if (i >= n) return;
      try {
        fn(i, t);
      } catch (...) {
        std::lock_guard<std::mutex> lk(m);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace hocc::annotate
