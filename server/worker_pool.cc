#include "server/worker_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

namespace furrow::server {

StatusOr<std::unique_ptr<WorkerPool>> WorkerPool::Start(const WorkerPoolOptions& options) {
  if (options.threads < 1) return Status::InvalidArgument("worker threads must be at least 1");
  if (options.max_queued < 0)
    return Status::InvalidArgument("the worker queue must not be negative");
  if (options.max_per_caller < 1) {
    return Status::InvalidArgument("heavy requests per caller must be at least 1");
  }
  std::unique_ptr<WorkerPool> pool(new WorkerPool(options));
  for (int i = 0; i < options.threads; ++i)
    pool->threads_.emplace_back([p = pool.get()] { p->Work(); });
  return pool;
}

WorkerPool::~WorkerPool() {
  Stop();
}

WorkerPool::Admission WorkerPool::Submit(const std::string& caller, Job&& job) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_) return Admission::kStopped;
    int& count = per_caller_[caller];
    if (count >= options_.max_per_caller) return Admission::kCallerBusy;
    // Jobs that would wait: those beyond the threads, idle or not.
    if (running_ + static_cast<int>(queue_.size()) >= options_.threads + options_.max_queued) {
      if (count == 0) per_caller_.erase(caller);
      return Admission::kQueueFull;
    }
    ++count;
    queue_.push_back({caller, std::move(job)});
  }
  wake_.notify_one();
  return Admission::kTaken;
}

std::string WorkerPool::MetricsText() {
  int running = 0, waiting = 0;
  {
    std::lock_guard<std::mutex> lock(mu_);
    running = running_;
    waiting = static_cast<int>(queue_.size());
  }
  return "# HELP furrow_heavy_requests Heavy requests (planning, reports, mission renders) on "
         "the worker pool.\n"
         "# TYPE furrow_heavy_requests gauge\n"
         "furrow_heavy_requests{state=\"running\"} " +
         std::to_string(running) + "\nfurrow_heavy_requests{state=\"waiting\"} " +
         std::to_string(waiting) + "\n";
}

void WorkerPool::Stop() {
  std::lock_guard<std::mutex> stop_lock(stop_mu_);
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& thread : threads_) thread.join();
  threads_.clear();
}

void WorkerPool::Work() {
  // Linux gives each thread its own nice value; the increment only lowers the priority, which
  // needs no privilege. Where it fails the pool still works, at the process's priority.
  const int tid = static_cast<int>(::syscall(SYS_gettid));
  errno = 0;
  const int nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(tid));
  if (errno == 0) ::setpriority(PRIO_PROCESS, static_cast<id_t>(tid), nice + kWorkerNiceIncrement);
  for (;;) {
    Queued job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and every taken job has run
      job = std::move(queue_.front());
      queue_.pop_front();
      ++running_;
    }
    std::function<void()> then;
    try {
      then = job.run();
    } catch (...) {
      // A job promises not to throw; if one does, the thread and the caller's count survive it.
    }
    job.run = nullptr;  // the job's captures go before the caller's count drops
    {
      std::lock_guard<std::mutex> lock(mu_);
      --running_;
      auto it = per_caller_.find(job.caller);
      if (it != per_caller_.end() && --it->second == 0) per_caller_.erase(it);
    }
    if (then) then();
  }
}

}  // namespace furrow::server
