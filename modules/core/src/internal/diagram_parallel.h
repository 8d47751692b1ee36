#pragma once
// PRIVATE to xsect::core. A minimal deterministic parallel loop over std::threads.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace xsect::core::internal {

/// Calls body(i) for i in [0, n) on up to `threads` threads (the caller's included).
/// Results must be written per index; the first exception is rethrown after joining.
template <class F>
void parallel_for(std::size_t n, int threads, F&& body) {
  const std::size_t nt = std::min<std::size_t>(std::max(threads, 1), n);
  if (nt <= 1 || n < 8) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    try {
      for (std::size_t i; (i = next.fetch_add(1)) < n;) body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < nt; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}


}  // namespace xsect::core::internal
