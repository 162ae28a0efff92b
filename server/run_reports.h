// RunReports: keeps the report of each run once it has ended, computed on its own thread (never
// on the threads that accept connections, nor on the fleet worker).
//
// Contract:
//  - Touch(run_id) queues a run: when it ended, or when samples of it were stored. It only
//    queues, so that any thread may call it (the telemetry writer's commit callback too).
//  - The thread takes a queued run settle_s after its last Touch (the robot's last batch often
//    lands just after its final state), flushes the telemetry writer, and when the run has
//    ended and holds no kept report, computes it (api::ComputeRunReport) and keeps it
//    (Store::SetRunReport). A sample stored after that clears the kept report (the writer does)
//    and its Touch computes it again; a report overtaken by samples while it was computed is
//    not kept and is computed again. Failures are logged; a GET then computes the report itself.
//  - Stop() (also the destructor) ends the thread; runs still queued are left to GETs.
#pragma once

#include <cstdint>
#include <memory>

#include "server/log.h"
#include "storage/store.h"

namespace furrow::server {

class RunReports {
 public:
  // `store` and `logger` (may be null) are not owned and must outlive the object.
  RunReports(storage::Store* store, Logger* logger, double settle_s);
  ~RunReports();
  RunReports(const RunReports&) = delete;
  RunReports& operator=(const RunReports&) = delete;

  void Touch(int64_t run_id);
  void Stop();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace furrow::server
