// A small fork-join pool for the CPU renderer: parallelFor(n, fn) runs fn(i, worker) for
// i in [0, n) on the calling thread plus `threads − 1` workers, with dynamic scheduling.
// Results must not depend on which worker ran an index (each index is computed wholly by one
// worker), which keeps the renderer's output independent of the thread count.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace handtrack::cpu {

class ThreadPool {
 public:
  /// `threads` >= 1 (the caller's thread counts as one).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  template <typename Fn>
  void parallelFor(std::size_t n, Fn&& fn) {
    auto thunk = [](void* ctx, std::size_t i, int worker) { (*static_cast<Fn*>(ctx))(i, worker); };
    run(n, thunk, &fn);
  }

 private:
  using Thunk = void (*)(void*, std::size_t, int);
  void run(std::size_t n, Thunk thunk, void* ctx);
  void workerLoop(int worker);
  void drain(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  std::uint64_t generation_ = 0;
  std::atomic<std::uint64_t> published_{0};  // generation_, readable without the mutex
  bool stop_ = false;
  int active_ = 0;  // workers still in the current job
  Thunk thunk_ = nullptr;
  void* ctx_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::exception_ptr error_;
};

}  // namespace handtrack::cpu
