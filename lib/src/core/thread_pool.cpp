#include "cmtm/core/thread_pool.hpp"

#include <algorithm>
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
  // Contiguous blocks: worker w takes [w n / size, (w + 1) n / size).
  const long first = static_cast<long>(worker) * n_ / size(), last = static_cast<long>(worker + 1) * n_ / size();
  try {
    for (long i = first; i < last; ++i) invoke_(body_, static_cast<int>(i), worker);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void ThreadPool::work(int worker) {
  long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    runBlock(worker);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_.notify_one();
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
    error_ = nullptr;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  runBlock(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return pending_ == 0; });
  body_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace cmtm
