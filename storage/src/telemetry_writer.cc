#include "telemetry_writer.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <utility>

namespace furrow::storage {

namespace {
// A locked database is another connection's write transaction, which ends soon: the batch is
// tried again after a backoff that doubles from kFirstBusyBackoff, rather than dropped.
constexpr int kBusyRetries = 4;
constexpr std::chrono::milliseconds kFirstBusyBackoff{50};
}  // namespace

SqliteTelemetryWriter::SqliteTelemetryWriter(std::unique_ptr<Connection> connection, int batch_rows,
                                             int flush_interval_ms)
    : connection_(std::move(connection)),
      batch_rows_(static_cast<size_t>(std::max(batch_rows, 1))),
      flush_interval_(std::max(flush_interval_ms, 0)),
      thread_([this] { Run(); }) {}

SqliteTelemetryWriter::~SqliteTelemetryWriter() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  work_cv_.notify_one();
  thread_.join();
}

void SqliteTelemetryWriter::Enqueue(std::vector<TelemetryRow> rows) {
  if (rows.empty()) return;
  bool wake = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (queue_.empty()) oldest_queued_ = std::chrono::steady_clock::now();
    queued_rows_ += rows.size();
    rows_enqueued_ += static_cast<int64_t>(rows.size());
    queue_.push_back(std::move(rows));
    // Wake the writer only when it has something new to decide: a first row starts its
    // deadline, a full batch ends the wait. Other enqueues leave it asleep.
    wake = queue_.size() == 1 || queued_rows_ >= batch_rows_;
  }
  if (wake) work_cv_.notify_one();
}

Status SqliteTelemetryWriter::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  const int64_t target = rows_enqueued_;
  if (rows_done_ < target) {
    flush_target_ = std::max(flush_target_, target);
    work_cv_.notify_one();
    done_cv_.wait(lock, [&] { return rows_done_ >= target; });
  }
  return std::exchange(unreported_error_, Status::Ok());
}

int64_t SqliteTelemetryWriter::RowsWritten() const {
  std::lock_guard<std::mutex> lock(mu_);
  return rows_written_;
}

int64_t SqliteTelemetryWriter::RowsDropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return rows_dropped_;
}

int64_t SqliteTelemetryWriter::BusyRetries() const {
  std::lock_guard<std::mutex> lock(mu_);
  return busy_retries_;
}

void SqliteTelemetryWriter::SetCommitCallback(CommitCallback callback) {
  std::lock_guard<std::mutex> lock(mu_);
  callback_ = std::move(callback);
}

void SqliteTelemetryWriter::SetFailureCallback(FailureCallback callback) {
  std::lock_guard<std::mutex> lock(mu_);
  failure_callback_ = std::move(callback);
}

StatusOr<std::string> SqliteTelemetryWriter::QueryText(const std::string& sql) {
  std::lock_guard<std::mutex> lock(connection_mu_);
  return connection_->QueryText(sql);
}

void SqliteTelemetryWriter::Run() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    work_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping with nothing left
    work_cv_.wait_until(lock, oldest_queued_ + flush_interval_, [&] {
      return stopping_ || queued_rows_ >= batch_rows_ || flush_target_ > rows_done_;
    });
    std::vector<std::vector<TelemetryRow>> chunks = std::move(queue_);
    queue_.clear();
    const size_t taken = std::exchange(queued_rows_, 0);
    lock.unlock();
    Status status = WriteAll(chunks);
    lock.lock();
    rows_done_ += static_cast<int64_t>(taken);
    if (!status.ok() && unreported_error_.ok()) unreported_error_ = std::move(status);
    done_cv_.notify_all();
  }
}

Status SqliteTelemetryWriter::WriteAll(const std::vector<std::vector<TelemetryRow>>& chunks) {
  std::lock_guard<std::mutex> connection_lock(connection_mu_);
  Status first_error;
  std::vector<const TelemetryRow*> batch;
  batch.reserve(batch_rows_);
  auto write = [&] {
    Status s = WriteBatchRetryingBusy(batch);
    if (!s.ok()) {
      const auto rows = static_cast<int64_t>(batch.size());
      FailureCallback callback;
      {
        std::lock_guard<std::mutex> lock(mu_);
        rows_dropped_ += rows;
        callback = failure_callback_;
      }
      if (callback) callback(s, rows);
      if (first_error.ok()) first_error = std::move(s);
    }
    batch.clear();
  };
  for (const std::vector<TelemetryRow>& chunk : chunks) {
    for (const TelemetryRow& row : chunk) {
      batch.push_back(&row);
      if (batch.size() == batch_rows_) write();
    }
  }
  if (!batch.empty()) write();
  return first_error;
}

Status SqliteTelemetryWriter::WriteBatchRetryingBusy(
    const std::vector<const TelemetryRow*>& batch) {
  Status s = WriteBatch(batch);
  std::chrono::milliseconds backoff = kFirstBusyBackoff;
  for (int retry = 0; retry < kBusyRetries && !s.ok(); ++retry, backoff *= 2) {
    // The failed call's own code: BEGIN IMMEDIATE is where a WAL writer meets the lock, and
    // a failed BEGIN leaves nothing to roll back that would overwrite it.
    const int code = sqlite3_errcode(connection_->db()) & 0xff;
    if (code != SQLITE_BUSY && code != SQLITE_LOCKED) break;
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++busy_retries_;
    }
    std::this_thread::sleep_for(backoff);
    s = WriteBatch(batch);
  }
  return s;
}

Status SqliteTelemetryWriter::WriteBatch(const std::vector<const TelemetryRow*>& batch) {
  Transaction tx(*connection_);
  if (Status s = tx.Begin(Transaction::Kind::kWrite); !s.ok()) return s;
  StatusOr<Statement> lookup = connection_->Prepare("SELECT mission_id FROM runs WHERE id = ?1");
  if (!lookup.ok()) return lookup.status();
  StatusOr<Statement> insert = connection_->Prepare(
      "INSERT OR IGNORE INTO telemetry (run_id, seq, t_s, x_m, y_m, heading_rad, speed_mps, "
      "lateral_error_m, heading_error_rad, segment, path_s_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
      "?8, ?9, ?10, ?11)");
  if (!insert.ok()) return insert.status();
  // A kept report covers the samples it was computed from: new ones clear it. The confirmed
  // position only grows (SQLite's two-argument max() is NULL when either is).
  StatusOr<Statement> count = connection_->Prepare(
      "UPDATE runs SET sample_count = sample_count + ?2, report_json = NULL, "
      "confirmed_s_m = max(coalesce(confirmed_s_m, ?3), coalesce(?3, confirmed_s_m)) "
      "WHERE id = ?1");
  if (!count.ok()) return count.status();

  // Runs cannot vanish during the batch: we hold the write lock. Looking each run up once
  // keeps one bad row from failing the foreign key and with it the whole batch.
  struct Run {
    int64_t mission_id = 0;  // 0: unknown run
    int64_t written = 0;
    std::optional<double> max_path_s_m;  // of the rows inserted
  };
  std::unordered_map<int64_t, Run> runs;
  std::vector<int64_t> run_order;
  int64_t written = 0, dropped = 0;
  for (const TelemetryRow* row : batch) {
    auto it = runs.find(row->run_id);
    if (it == runs.end()) {
      lookup->Bind(1, row->run_id);
      StatusOr<bool> found = lookup->Step();
      if (!found.ok()) return found.status();
      Run run;
      if (*found) run.mission_id = lookup->Int(0);
      lookup->Reset();
      it = runs.emplace(row->run_id, run).first;
      if (*found) run_order.push_back(row->run_id);
    }
    if (it->second.mission_id == 0 || row->seq < 0) {
      ++dropped;
      continue;
    }
    insert->Bind(1, row->run_id)
        .Bind(2, row->seq)
        .Bind(3, row->t_s)
        .Bind(4, row->x_m)
        .Bind(5, row->y_m)
        .Bind(6, row->heading_rad)
        .Bind(7, row->speed_mps)
        .Bind(8, row->lateral_error_m)
        .Bind(9, row->heading_error_rad)
        .Bind(10, row->segment);
    // NULL also for a non-finite value, which SQLite would store as NULL (NaN) or as a number no
    // path has (infinity).
    const bool positioned = row->path_s_m && std::isfinite(*row->path_s_m);
    if (positioned) {
      insert->Bind(11, *row->path_s_m);
    } else {
      insert->BindNull(11);
    }
    Status s = insert->Run();
    insert->Reset();
    if (!s.ok()) return s;
    const int64_t changes = sqlite3_changes(connection_->db());
    it->second.written += changes;
    written += changes;
    if (changes > 0 && positioned) {
      it->second.max_path_s_m =
          std::max(it->second.max_path_s_m.value_or(*row->path_s_m), *row->path_s_m);
    }
  }
  for (int64_t run_id : run_order) {
    const Run& run = runs[run_id];
    if (run.written == 0) continue;
    count->Bind(1, run_id).Bind(2, run.written);
    if (run.max_path_s_m) {
      count->Bind(3, *run.max_path_s_m);
    } else {
      count->BindNull(3);
    }
    Status s = count->Run();
    count->Reset();
    if (!s.ok()) return s;
  }
  if (Status s = tx.Commit(); !s.ok()) return s;

  CommitCallback callback;
  {
    std::lock_guard<std::mutex> lock(mu_);
    rows_written_ += written;
    rows_dropped_ += dropped;
    callback = callback_;
  }
  if (callback) {
    for (int64_t run_id : run_order) callback(runs[run_id].mission_id, run_id);
  }
  return Status::Ok();
}

}  // namespace furrow::storage
