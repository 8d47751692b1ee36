// The persistent thread pool of parallel_for (xsect/meshing/parallel.h), shared by the core
// and the fairing.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "xsect/meshing/parallel.h"

namespace xsect::meshing {
namespace {

thread_local bool t_in_job = false;  // nested calls run on the caller alone

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
  }

  /// \pre the caller holds `busy_`.
  void run(std::size_t helpers, void (*fn)(void*), void* ctx) {
    {
      std::lock_guard<std::mutex> lock(m_);
      while (threads_.size() < helpers) threads_.emplace_back([this] { loop(); });
      fn_ = fn;
      ctx_ = ctx;
      wanted_ = helpers;
      open_ = true;
      ++generation_;
    }
    wake_.notify_all();
    t_in_job = true;
    fn(ctx);
    t_in_job = false;
    std::unique_lock<std::mutex> lock(m_);
    open_ = false;  // helpers that wake from now on do not join
    done_.wait(lock, [this] { return active_ == 0; });
    fn_ = nullptr;
  }

  std::mutex busy_;  // one job at a time

 private:
  void loop() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (!open_ || wanted_ == 0) continue;
      --wanted_;
      ++active_;
      void (*fn)(void*) = fn_;
      void* ctx = ctx_;
      lock.unlock();
      t_in_job = true;
      fn(ctx);
      t_in_job = false;
      lock.lock();
      if (--active_ == 0) done_.notify_one();
    }
  }

  std::mutex m_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> threads_;
  void (*fn_)(void*) = nullptr;
  void* ctx_ = nullptr;
  std::size_t wanted_ = 0, active_ = 0;
  bool open_ = false, stop_ = false;
  std::uint64_t generation_ = 0;
};

Pool& pool() {
  static Pool p;  // joined at exit (its threads are idle then)
  return p;
}

}  // namespace

void run_on_pool(std::size_t helpers, void (*fn)(void*), void* ctx) {
  if (helpers == 0 || t_in_job) {
    fn(ctx);
    return;
  }
  Pool& p = pool();
  std::unique_lock<std::mutex> busy(p.busy_, std::try_to_lock);
  if (!busy.owns_lock()) {
    fn(ctx);
    return;
  }
  p.run(helpers, fn, ctx);
}

}  // namespace xsect::meshing
