#include "cmtm/core/thread_pool.hpp"

#include <algorithm>
#include <chrono>
#include <string>
#include <system_error>

#include "cmtm/core/error.hpp"

namespace cmtm {

ThreadPool::ThreadPool(int threads) {
  if (threads < 0 || threads > kMaxThreads)
    throw Error("threads: must be in [0, " + std::to_string(kMaxThreads) + "] (0: one per core), not " + std::to_string(threads));
  if (threads == 0) threads = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, kMaxThreads);
  try {
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
  } catch (const std::exception& e) {  // std::system_error (EAGAIN), or std::bad_alloc
    // The destructor does not run for a constructor that throws: stop the started workers here, or their joinable
    // std::threads would terminate the process (and a waiting caller would hang).
    const int started = static_cast<int>(workers_.size()) + 1;
    stopWorkers();
    throw Error("threads: the system could not start thread " + std::to_string(started + 1) + " of " +
                std::to_string(threads) + " (" + e.what() + "); use fewer threads");
  }
}

ThreadPool::~ThreadPool() { stopWorkers(); }

void ThreadPool::stopWorkers() noexcept {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
}

void ThreadPool::runBlock(int worker) {
  // Chunks claimed from the shared counter until none is left; a body that throws ends this worker's claims.
  try {
    for (;;) {
      const long first = next_.fetch_add(chunk_, std::memory_order_relaxed);
      if (first >= n_) break;
      const long last = std::min<long>(first + chunk_, n_);
      for (long i = first; i < last; ++i) invoke_(body_, static_cast<int>(i), worker);
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

namespace {

// How long a thread that is done spins on an atomic before it sleeps on a condition variable. A wake-up through the
// kernel costs tens of microseconds on this VM, a large part of a 2-thread batch call of B = 64 states (RNEA on Talos:
// 270 us on one thread); a thread still spinning when the next call comes needs none. Measured with cmtm-batch-bench
// (B = 64, four runs each, its calls interleaved with single-thread work): 2-thread speed-ups 1.50-1.70 (Talos) and
// 1.62-1.84 (serial:80) by median with fixed blocks and no spin, 1.74-1.82 / 1.79-1.86 with chunks and 100 us,
// 1.85-1.94 / 1.75-1.87 with 1 ms. The cost is up to 1 ms of a core after each parallel loop.
constexpr std::chrono::microseconds kSpin{1000};

template <class Ready>
bool spinUntil(const Ready& ready) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int k = 0;; ++k) {
    if (ready()) return true;
    if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
}

}  // namespace

void ThreadPool::work(int worker) {
  long seen = 0;
  for (;;) {
    spinUntil([&] { return generation_.load(std::memory_order_acquire) != seen; });
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
      if (stop_) return;
      seen = generation_.load(std::memory_order_relaxed);
    }
    runBlock(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) done_.notify_one();
    }
  }
}

void ThreadPool::run(int n, Invoke invoke, void* body) {
  if (n <= 0) return;
  if (workers_.empty()) {  // one thread: no locking, no waking
    for (int i = 0; i < n; ++i) invoke(body, i, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    invoke_ = invoke;
    body_ = body;
    n_ = n;
    chunk_ = std::max<long>(1, n / (16L * size()));
    next_.store(0, std::memory_order_relaxed);  // published to the workers by the mutex and the wake-up
    error_ = nullptr;
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_.notify_all();
  runBlock(0);
  spinUntil([&] { return pending_.load(std::memory_order_acquire) == 0; });
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return pending_.load(std::memory_order_relaxed) == 0; });
  body_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace cmtm
