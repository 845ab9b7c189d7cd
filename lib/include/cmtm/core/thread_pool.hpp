// A fixed pool of worker threads for loops over independent samples (trajectory evaluations, docs/architecture.md).
// parallelFor(n, body) calls body(i, worker) once for every i in [0, n), worker in [0, size()), and returns when all
// are done; the caller's thread is worker 0. Workers claim contiguous chunks of indices in rising order from a shared
// counter (about 16 chunks per worker: a worker slowed by the machine takes fewer, where fixed blocks made the whole
// loop wait for it), so which worker runs index i depends on timing, but its work never does: each worker owns its
// workspace as scratch only, and a caller that reduces the per-index results in index order gets bitwise the same
// answer with 1 or N threads. The indices one worker runs within a call still rise.
#pragma once

#include <atomic>
#include <condition_variable>
#include <exception>
#include <type_traits>
#include <mutex>
#include <thread>
#include <vector>

namespace cmtm {

// The most workers a pool accepts: the sample loops have a few hundred samples, and beyond this threads only cost.
constexpr int kMaxThreads = 256;

class ThreadPool {
 public:
  // `threads` workers in all (>= 1; the caller's thread counts as one), at most kMaxThreads; 0 means
  // std::thread::hardware_concurrency(). When the system cannot start a thread (a memory or process limit), the
  // threads already started are stopped and joined and cmtm::Error says so: never a deadlock or std::terminate.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  // Runs body(i, worker) for i in [0, n). The first exception thrown by a body is rethrown here (after all stop).
  // The body is called through a plain pointer, not copied into a std::function: nothing is allocated per call.
  template <class Body>
  void parallelFor(int n, Body&& body) {
    using B = std::remove_reference_t<Body>;
    run(n, [](void* b, int i, int w) { (*static_cast<B*>(b))(i, w); }, const_cast<void*>(static_cast<const void*>(&body)));
  }

 private:
  using Invoke = void (*)(void* body, int index, int worker);
  void run(int n, Invoke invoke, void* body);
  void work(int worker);
  void runBlock(int worker);
  void stopWorkers() noexcept;

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  Invoke invoke_ = nullptr;
  void* body_ = nullptr;
  int n_ = 0;
  long chunk_ = 1;                 // indices per claim
  std::atomic<long> next_{0};      // the first unclaimed index
  // Written under mutex_; atomic so that a thread done with its work can spin on them briefly before it sleeps.
  std::atomic<long> generation_{0};
  std::atomic<int> pending_{0};
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace cmtm
