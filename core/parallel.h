// The one thread pool helper of hocc (std::thread, no extra dependency): a parallel loop over an
// index range in dynamically taken chunks, so that both cores stay busy when items differ in cost.
// Results must depend only on the indices, never on which worker ran them (determinism).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace hocc {

/// The most worker threads a caller may ask for: more is a typo (each thread costs memory).
inline constexpr int kMaxThreads = 1024;

/// The default worker count: HOCC_THREADS when it is set to 1..kMaxThreads (a batch job's
/// allocation), else the number of hardware threads (2 when unknown).
inline int default_threads() {
  if (const char* env = std::getenv("HOCC_THREADS")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && v > 0 && v <= kMaxThreads) return int(v);
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 2 : int(hw);
}

/// Worker count: `requested` if > 0, else default_threads().
inline int resolve_threads(int requested) { return requested > 0 ? requested : default_threads(); }

/// Runs body over [0, n) in chunks of at most `grain` indices on up to `threads` workers (0 = all hardware
/// threads; never more workers than chunks), the calling thread being worker 0. body is called as
/// body(begin, end, worker) or body(begin, end); worker in [0, threads) lets a caller keep scratch
/// space per worker. The first exception thrown by body stops the other workers from taking new
/// chunks and is rethrown here after all have joined.
template <class F>
void parallel_for(size_t n, int threads, size_t grain, F&& body) {
  grain = std::max<size_t>(1, grain);
  auto call = [&](size_t b, size_t e, int w) {
    if constexpr (std::is_invocable_v<F&, size_t, size_t, int>) body(b, e, w);
    else body(b, e);
  };
  const size_t chunks = (n + grain - 1) / grain;
  const int nt = int(std::min<size_t>(size_t(resolve_threads(threads)), chunks));
  if (nt <= 1) {  // the same chunks in order: body may rely on end - begin <= grain
    for (size_t b = 0; b < n; b += grain) call(b, std::min(n, b + grain), 0);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex m;
  auto worker = [&](int w) {
    while (!stop) {
      const size_t b = next.fetch_add(grain);
      if (b >= n) return;
      try {
        call(b, std::min(n, b + grain), w);
      } catch (...) {
        std::lock_guard<std::mutex> lk(m);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < nt; ++w) pool.emplace_back(worker, w);
  worker(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace hocc
