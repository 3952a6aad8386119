// Splitting a loop over a few threads (the decoder's transforms, motion compensation and
// text formatting are independent per signal, vertex or line).
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "codec/coverage/coverage.h"

namespace famc::decoder {

// Threads to use for `threads` (0 = one per hardware thread).
inline int thread_count(int threads) {
  if (threads > 0) return threads;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 8u));
}

namespace detail {

// Worker threads kept for the process: starting a thread costs 30 us of CPU and more of wall
// time on the machines famc is measured on, and the LD decoder splits every layer of every
// frame. Callers wait by running queued pieces themselves, so that callers on several threads
// (or pieces that split again) always make progress.
class WorkerPool {
 public:
  static WorkerPool& instance() {
    static WorkerPool pool(static_cast<size_t>(thread_count(0)) - 1);
    return pool;
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  // Queues a task for the next free worker (or a waiting caller) and returns.
  void post(std::function<void()> task) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(task));
    }
    wake_.notify_one();
  }

  // Runs the pieces, `first` on the calling thread, and returns when all are done.
  void run(const std::function<void()>& first, std::vector<std::function<void()>>& others) {
    size_t left = others.size();
    std::condition_variable done;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& piece : others)
        queue_.push_back([&piece, &left, &done, this] {
          piece();
          std::lock_guard<std::mutex> l(mutex_);
          if (--left == 0) done.notify_all();
        });
    }
    wake_.notify_all();
    first();
    std::unique_lock<std::mutex> lock(mutex_);
    while (left > 0) {
      if (queue_.empty()) {
        done.wait(lock);
        continue;
      }
      std::function<void()> task = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      task();
      lock.lock();
    }
  }

 private:
  explicit WorkerPool(size_t workers) {
    for (size_t i = 0; i < workers; ++i) workers_.emplace_back([this] { work(); });
  }
  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping
      std::function<void()> task = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      task();
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  std::vector<std::thread> workers_;
  bool stop_ = false;
};

}  // namespace detail

// One thread kept for jobs run one at a time (a thread started for each costs its start, and
// on the machines famc is measured on the wait for a core): submit() hands a job over once the
// previous one has started, wait() returns when none is left, with whether all returned true.
class SerialWorker {
 public:
  SerialWorker() : thread_([this] { run(); }) {}
  ~SerialWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  void submit(std::function<bool()> job) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !job_; });
    job_ = std::move(job);
    ++pending_;
    lock.unlock();
    changed_.notify_all();
  }
  // When every job submitted has finished: whether all returned true since the last wait().
  bool wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return pending_ == 0; });
    return std::exchange(ok_, true);
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      changed_.wait(lock, [this] { return stop_ || job_; });
      if (!job_) return;  // stopping, nothing left
      std::function<bool()> job = std::move(job_);
      job_ = nullptr;  // the slot is free for the next one
      changed_.notify_all();
      lock.unlock();
      const bool ok = job();
      lock.lock();
      ok_ = ok_ && ok;
      --pending_;
      changed_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::function<bool()> job_;
  size_t pending_ = 0;  // submitted, not finished
  bool ok_ = true, stop_ = false;
  std::thread thread_;  // last: started once the rest is there
};

// A job that runs on a worker of the pool while its caller goes on with other work, for work
// that does not depend on it. wait() returns once it has run: on the calling thread, if no
// worker had taken it yet (so that a busy pool never makes it wait). With one thread the job
// runs in the constructor.
class BackgroundJob {
 public:
  BackgroundJob(std::function<void()> job, int threads) {
    if (threads <= 1) {
      job();
      return;
    }
    state_ = std::make_shared<State>();
    state_->job = [job = std::move(job), recorder = coverage::active()] {
      coverage::Scope scope(recorder);  // the workers record coverage where their caller does
      job();
    };
    detail::WorkerPool::instance().post([state = state_] { state->run(); });
  }
  BackgroundJob(const BackgroundJob&) = delete;
  BackgroundJob& operator=(const BackgroundJob&) = delete;
  ~BackgroundJob() { wait(); }  // the job may use what its caller owns
  // Several threads may wait at once (state_ does not change until the destructor).
  void wait() {
    if (!state_) return;
    State& state = *state_;
    state.run();  // unless a worker has taken it
    std::unique_lock<std::mutex> lock(state.mutex);
    state.changed.wait(lock, [&state] { return state.done; });
  }

 private:
  struct State {
    std::mutex mutex;
    std::condition_variable changed;
    std::function<void()> job;  // empty once taken
    bool done = false;
    void run() {
      std::function<void()> taken;
      {
        std::lock_guard<std::mutex> lock(mutex);
        taken = std::move(job);
        job = nullptr;
      }
      if (!taken) return;
      taken();
      std::lock_guard<std::mutex> lock(mutex);
      done = true;
      changed.notify_all();
    }
  };
  std::shared_ptr<State> state_;
};

// Calls fn(begin, end) on consecutive pieces of [0, n), at least `grain` items each, on up
// to `threads` threads (the calling one included); returns when all are done.
inline void parallel_for(size_t n, int threads, size_t grain,
                         const std::function<void(size_t, size_t)>& fn) {
  size_t pieces = std::min(static_cast<size_t>(std::max(threads, 1)), grain ? n / grain : n);
  if (pieces <= 1) {
    if (n) fn(0, n);
    return;
  }
  const size_t step = (n + pieces - 1) / pieces;
  // The workers record coverage where their caller does.
  coverage::Recorder* recorder = coverage::active();
  std::vector<std::function<void()>> others;
  for (size_t b = step; b < n; b += step)
    others.emplace_back([&fn, recorder, b, e = std::min(n, b + step)] {
      coverage::Scope scope(recorder);
      fn(b, e);
    });
  detail::WorkerPool::instance().run([&] { fn(0, std::min(n, step)); }, others);
}

}  // namespace famc::decoder
