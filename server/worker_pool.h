// WorkerPool: the threads that run CPU-heavy request work (planning, reports, large renders)
// apart from the I/O threads, so that a burst of heavy requests cannot keep the daemon from
// accepting, reading and answering light ones. Free of Beast and Asio.
//
// Contract:
//  - Submit() either takes the job or refuses it at once, never blocking: kQueueFull when
//    every thread is busy and max_queued jobs already wait for one (0: none waits), kCallerBusy
//    when `caller` already has max_per_caller jobs waiting or running ("" is a caller like any
//    other), kStopped after Stop(). A taken job runs on one of `threads` threads, in submission
//    order; its caller's count drops when it returns.
//  - Jobs must not throw (the pool catches and drops an exception so that its thread survives).
//  - The threads run at a lower CPU priority (nice + kWorkerNiceIncrement, Linux) than the
//    rest of the process: on a busy machine the I/O threads win the CPU.
//  - Stop() (also run by the destructor) takes no more jobs, lets every taken job run and joins
//    the threads. It is idempotent and may not be called from a job.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "engine/status.h"

namespace furrow::server {

struct WorkerPoolOptions {
  int threads = 2;
  int max_queued = 16;     // jobs waiting for a thread
  int max_per_caller = 4;  // jobs waiting or running per caller
};

// The nice increment of the pool's threads.
constexpr int kWorkerNiceIncrement = 5;

class WorkerPool {
 public:
  enum class Admission { kTaken, kQueueFull, kCallerBusy, kStopped };

  // Fails with kInvalidArgument on bad options.
  static StatusOr<std::unique_ptr<WorkerPool>> Start(const WorkerPoolOptions& options);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Runs on a worker thread and returns what to do once the job's share of the pool (its
  // caller's count) is free again, e.g. post the answer: a caller that gets its answer may
  // send the next request at once.
  using Job = std::function<std::function<void()>()>;
  // `job` is moved from only when it is taken.
  Admission Submit(const std::string& caller, Job&& job);
  void Stop();

  const WorkerPoolOptions& options() const { return options_; }
  // Prometheus text: the jobs running and waiting (gauge furrow_heavy_requests{state}).
  std::string MetricsText();

 private:
  struct Queued {
    std::string caller;
    Job run;
  };

  explicit WorkerPool(const WorkerPoolOptions& options) : options_(options) {}
  void Work();

  const WorkerPoolOptions options_;
  std::mutex mu_;
  std::condition_variable wake_;
  std::deque<Queued> queue_;                         // guarded by mu_
  std::unordered_map<std::string, int> per_caller_;  // waiting or running, guarded by mu_
  int running_ = 0;                                  // jobs on a thread, guarded by mu_
  bool stopping_ = false;                            // guarded by mu_
  std::vector<std::thread> threads_;
  std::mutex stop_mu_;
};

}  // namespace furrow::server
