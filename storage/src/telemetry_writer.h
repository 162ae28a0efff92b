// The TelemetryWriter of the SQLite store: one thread with its own connection that drains a queue
// in batches, each batch one BEGIN IMMEDIATE transaction.
//
// Contract: a batch is committed when the queue holds `batch_rows` rows, when its oldest row has
// waited `flush_interval_ms`, on Flush() and on destruction (which writes everything queued and
// joins the thread). Rows of unknown missions and rows with a negative seq are dropped and
// counted; a duplicate (mission_id, seq) keeps the first row stored. A batch that meets a locked
// database (SQLITE_BUSY after the connection's busy timeout) is tried again after 50, 100, 200
// and 400 ms, each retry counted (BusyRetries). A batch that fails otherwise (disk full, ...),
// or is still locked out, is rolled back and its rows are lost; the next Flush() reports the error,
// and the commit callback does not hear of it (furrowd acknowledges none of it, so the robot
// re-sends). The thread goes on with the next batch.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sqlite.h"
#include "storage/store.h"

namespace furrow::storage {

class SqliteTelemetryWriter final : public TelemetryWriter {
 public:
  SqliteTelemetryWriter(std::unique_ptr<Connection> connection, int batch_rows,
                        int flush_interval_ms);
  ~SqliteTelemetryWriter() override;

  void Enqueue(std::vector<TelemetryRow> rows) override;
  Status Flush() override;
  int64_t RowsWritten() const override;
  int64_t RowsDropped() const override;
  int64_t BusyRetries() const override;
  void SetCommitCallback(CommitCallback callback) override;
  void SetFailureCallback(FailureCallback callback) override;

  // Runs a query on the writer's connection between batches (the store's diagnostics).
  StatusOr<std::string> QueryText(const std::string& sql);

 private:
  void Run();
  // Writes the rows in transactions of at most batch_rows_ rows; returns the first failure.
  Status WriteAll(const std::vector<std::vector<TelemetryRow>>& chunks);
  Status WriteBatch(const std::vector<const TelemetryRow*>& batch);
  // WriteBatch(), tried again while the database is locked, up to kBusyRetries times.
  Status WriteBatchRetryingBusy(const std::vector<const TelemetryRow*>& batch);

  std::mutex connection_mu_;  // held while a batch is written
  const std::unique_ptr<Connection> connection_;
  const size_t batch_rows_;
  const std::chrono::milliseconds flush_interval_;

  mutable std::mutex mu_;
  std::condition_variable work_cv_;  // the writer waits for rows, a flush or stop
  std::condition_variable done_cv_;  // Flush() waits for rows_done_
  std::vector<std::vector<TelemetryRow>> queue_;
  size_t queued_rows_ = 0;
  std::chrono::steady_clock::time_point oldest_queued_;
  int64_t rows_enqueued_ = 0;  // ever, a ticket for Flush()
  int64_t rows_done_ = 0;      // ever: committed, dropped, duplicate or failed
  int64_t flush_target_ = 0;   // commit now up to this ticket
  bool stopping_ = false;
  Status unreported_error_;
  int64_t rows_written_ = 0;
  int64_t rows_dropped_ = 0;
  int64_t busy_retries_ = 0;
  CommitCallback callback_;
  FailureCallback failure_callback_;

  std::thread thread_;  // last: starts after every member above is initialised
};

}  // namespace furrow::storage
