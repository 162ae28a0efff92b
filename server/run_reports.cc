#include "server/run_reports.h"

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "api/run_report.h"

namespace furrow::server {
namespace {

using SteadyClock = std::chrono::steady_clock;

}  // namespace

struct RunReports::State {
  storage::Store* store;
  Logger* logger;
  SteadyClock::duration settle;
  std::mutex mu;
  std::condition_variable cv;
  bool stopped = false;
  std::map<int64_t, SteadyClock::time_point> due;  // run -> when to look at it
  std::thread thread;

  void Log(LogLevel level, std::string_view event, const nlohmann::json& fields) {
    if (logger != nullptr) logger->Log(level, event, fields);
  }

  // Keeps the run's report if it has ended and has none; false when it must be tried again.
  bool Keep(int64_t run_id) {
    if (Status flushed = store->telemetry_writer().Flush(); !flushed.ok()) {
      Log(LogLevel::kWarn, "run_report_not_kept",
          {{"run_id", run_id}, {"error", flushed.ToString()}});
    }
    StatusOr<storage::RunRecord> run = store->GetRun(run_id);
    if (!run.ok() || !storage::IsEnded(run->status) || !run->report_json.empty()) return true;
    StatusOr<storage::MissionRecord> mission = store->GetMission(run->mission_id);
    if (!mission.ok()) return true;
    StatusOr<api::RunReport> report = api::ComputeRunReport(*store, *mission, &*run);
    if (!report.ok()) {
      Log(LogLevel::kError, "run_report_failed",
          {{"run_id", run_id}, {"error", report.status().ToString()}});
      return true;
    }
    const Status kept = store->SetRunReport(run_id, report->json, report->covered_sample_count);
    if (kept.code() == StatusCode::kFailedPrecondition) return false;  // samples came meanwhile
    if (!kept.ok()) {
      Log(LogLevel::kError, "run_report_failed", {{"run_id", run_id}, {"error", kept.ToString()}});
    }
    return true;
  }

  void Run() {
    std::unique_lock<std::mutex> lock(mu);
    while (!stopped) {
      if (due.empty()) {
        cv.wait(lock, [&] { return stopped || !due.empty(); });
        continue;
      }
      auto next = due.begin();
      for (auto it = due.begin(); it != due.end(); ++it) {
        if (it->second < next->second) next = it;
      }
      if (SteadyClock::now() < next->second) {
        cv.wait_until(lock, next->second);
        continue;
      }
      const int64_t run_id = next->first;
      due.erase(next);
      lock.unlock();
      const bool done = Keep(run_id);
      lock.lock();
      if (!done) due.emplace(run_id, SteadyClock::now() + settle);
    }
  }
};

RunReports::RunReports(storage::Store* store, Logger* logger, double settle_s)
    : state_(std::make_unique<State>()) {
  state_->store = store;
  state_->logger = logger;
  state_->settle =
      std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(settle_s));
  state_->thread = std::thread([state = state_.get()] { state->Run(); });
}

RunReports::~RunReports() {
  Stop();
}

void RunReports::Touch(int64_t run_id) {
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    if (state_->stopped) return;
    state_->due[run_id] = SteadyClock::now() + state_->settle;
  }
  state_->cv.notify_one();
}

void RunReports::Stop() {
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    state_->stopped = true;
  }
  state_->cv.notify_one();
  if (state_->thread.joinable()) state_->thread.join();
}

}  // namespace furrow::server
