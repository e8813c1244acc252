// HalfWorker: one more thread, kept for a whole job, that runs the second half of each split step —
// run() hands it a task, wait() returns once the task is done — so a job of many short steps pays
// for one thread, not one per step (the Cholesky's split supernodes, the metric's CG iterations).
// A task must not throw (catch inside it and report after wait()). Without threads (the
// single-threaded wasm build) run() runs the task at once.
#pragma once

#include <functional>

#include "core/common/threads.h"

#if MF_HAS_THREADS
#include <condition_variable>
#include <mutex>
#include <thread>
#endif

namespace mf {

#if MF_HAS_THREADS
class HalfWorker {
 public:
  HalfWorker() : thread_([this] { loop(); }) {}
  HalfWorker(const HalfWorker&) = delete;
  HalfWorker& operator=(const HalfWorker&) = delete;
  ~HalfWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void run(std::function<void()> task) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = std::move(task);
      pending_ = true;
    }
    wake_.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [&] { return !pending_; });
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return pending_ || quit_; });
      if (!pending_) return;
      std::function<void()> task = std::move(task_);
      lock.unlock();
      task();
      lock.lock();
      pending_ = false;
      wake_.notify_all();
    }
  }
  std::mutex mutex_;
  std::condition_variable wake_;
  std::function<void()> task_;
  bool pending_ = false, quit_ = false;
  std::thread thread_;  // last: starts once the members above exist
};
#else
class HalfWorker {
 public:
  void run(const std::function<void()>& task) { task(); }
  void wait() {}
};
#endif

}  // namespace mf
