#pragma once
/// xsect::meshing — a minimal deterministic parallel loop on a persistent pool of std::threads
/// (src/parallel.cpp), shared by the core (its diagram, conforming, rounding) and the fairing
/// (its guard). One pool per process.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>

namespace xsect::meshing {

/// Runs fn(ctx) on the calling thread and on up to `helpers` threads of a process-wide
/// pool (started on first use and kept: starting threads per loop cost more than the
/// smallest inputs' loops saved), and returns when every copy that started has returned.
/// fn must tolerate being run by fewer copies than asked (a copy that starts after the work
/// is done returns at once; parallel_for's loop does). A call from inside a pool job, or
/// while another thread holds the pool, runs fn on the caller alone.
void run_on_pool(std::size_t helpers, void (*fn)(void*), void* ctx);

/// Calls body(i) for i in [0, n) on up to `threads` threads (the caller's included).
/// Results must be written per index (then they do not depend on `threads`); the first
/// exception is rethrown after every thread has left the loop.
template <class F>
void parallel_for(std::size_t n, int threads, F&& body) {
  const std::size_t nt = std::min<std::size_t>(std::max(threads, 1), n);
  if (nt <= 1 || n < 8) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  // Indices are taken in blocks (about 16 per thread over the loop), not one at a time: a
  // shared counter bumped per index by two threads cost more than short bodies did.
  const std::size_t block = std::max<std::size_t>(1, n / (16 * nt));
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      for (std::size_t b; (b = next.fetch_add(block)) < n;)
        for (std::size_t i = b, e = std::min(n, b + block); i < e; ++i) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  run_on_pool(nt - 1, [](void* w) { (*static_cast<decltype(worker)*>(w))(); }, &worker);
  if (error) std::rethrow_exception(error);
}

/// A ParallelLoop (soup_defects.h) on up to `threads` threads of the pool.
inline std::function<void(std::size_t, const std::function<void(std::size_t)>&)> pool_loop(int threads) {
  return [threads](std::size_t n, const std::function<void(std::size_t)>& body) { parallel_for(n, threads, body); };
}

}  // namespace xsect::meshing
