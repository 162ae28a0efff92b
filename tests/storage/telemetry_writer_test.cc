// The telemetry writer and telemetry reads: duplicates, unknown runs, batching triggers,
// Flush and destructor semantics, the commit callback, queries and summaries.
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

#include "storage_fixture.h"

namespace furrow::storage {
namespace {

// Waits (on a condition variable, not a sleep) for the commit callback to report a run.
class CommitWatcher {
 public:
  explicit CommitWatcher(TelemetryWriter& writer) {
    writer.SetCommitCallback([this](int64_t, int64_t run_id) {
      std::lock_guard<std::mutex> lock(mu_);
      committed_.insert(run_id);
      cv_.notify_all();
    });
  }
  bool WaitFor(int64_t run_id) {
    std::unique_lock<std::mutex> lock(mu_);
    return cv_.wait_for(lock, std::chrono::seconds(30),
                        [&] { return committed_.count(run_id) > 0; });
  }
  std::set<int64_t> Committed() {
    std::lock_guard<std::mutex> lock(mu_);
    return committed_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::set<int64_t> committed_;
};

std::vector<int64_t> Seqs(const StatusOr<std::vector<TelemetryRow>>& rows) {
  EXPECT_TRUE(rows.ok()) << rows.status().ToString();
  std::vector<int64_t> seqs;
  if (rows.ok()) {
    for (const TelemetryRow& row : *rows) seqs.push_back(row.seq);
  }
  return seqs;
}

class TelemetryTest : public StoreTest {
 protected:
  void SetUp() override {
    // Long interval, big batches: rows reach the file only through the trigger under test.
    options_.telemetry_flush_interval_ms = 600000;
    options_.telemetry_batch_rows = 100000;
    StoreTest::SetUp();
    mission_ = AddMission(AddField());
    run_ = AddRun(mission_);
  }
  TelemetryWriter& writer() { return store_->telemetry_writer(); }
  void StoreSeqs(std::initializer_list<int64_t> seqs) {
    std::vector<TelemetryRow> rows;
    for (int64_t seq : seqs) rows.push_back(Row(run_, seq));
    writer().Enqueue(std::move(rows));
    ASSERT_TRUE(writer().Flush().ok());
  }
  int64_t mission_ = 0;
  int64_t run_ = 0;
};

TEST_F(TelemetryTest, RowsReadBackWithEveryValue) {
  TelemetryRow row = Row(run_, 7);
  writer().Enqueue({row});
  ASSERT_TRUE(writer().Flush().ok());
  StatusOr<std::vector<TelemetryRow>> rows = store_->ReadTelemetry(run_, {});
  ASSERT_TRUE(rows.ok());
  ASSERT_EQ(rows->size(), 1u);
  const TelemetryRow& got = (*rows)[0];
  EXPECT_EQ(got.mission_id, mission_);
  EXPECT_EQ(got.run_id, run_);
  EXPECT_EQ(got.seq, 7);
  EXPECT_EQ(got.t_s, row.t_s);
  EXPECT_EQ(got.x_m, row.x_m);
  EXPECT_EQ(got.y_m, row.y_m);
  EXPECT_EQ(got.heading_rad, row.heading_rad);
  EXPECT_EQ(got.speed_mps, row.speed_mps);
  EXPECT_EQ(got.lateral_error_m, row.lateral_error_m);
  EXPECT_EQ(got.heading_error_rad, row.heading_error_rad);
  EXPECT_EQ(got.segment, row.segment);
  EXPECT_EQ(got.path_s_m, row.path_s_m);
}

// A second connection holds the write lock for longer than the busy timeout: the batch is
// tried again once the lock is gone, not dropped.
TEST_F(TelemetryTest, ABatchThatMeetsALockedDatabaseIsRetriedNotDropped) {
  options_.busy_timeout_ms = 20;
  Reopen();
  RawDb holder(options_.path);
  holder.Exec("BEGIN IMMEDIATE");
  writer().Enqueue({Row(run_, 0), Row(run_, 1)});
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(120));
    holder.Exec("COMMIT");
  });
  const Status flushed = writer().Flush();
  release.join();
  EXPECT_TRUE(flushed.ok()) << flushed.ToString();
  EXPECT_EQ(writer().RowsWritten(), 2);
  EXPECT_EQ(writer().RowsDropped(), 0);
  EXPECT_GE(writer().BusyRetries(), 1);
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {})), (std::vector<int64_t>{0, 1}));
}

// A sample without a path position, or with a non-finite one, reads back without one.
TEST_F(TelemetryTest, MissingOrNonFinitePathPositionsReadBackAsNone) {
  std::vector<TelemetryRow> rows = {Row(run_, 0), Row(run_, 1), Row(run_, 2), Row(run_, 3)};
  rows[0].path_s_m = std::nullopt;
  rows[1].path_s_m = std::nan("");
  rows[2].path_s_m = HUGE_VAL;
  writer().Enqueue(rows);
  ASSERT_TRUE(writer().Flush().ok());
  StatusOr<std::vector<TelemetryRow>> got = store_->ReadTelemetry(run_, {});
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got->size(), 4u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ((*got)[i].path_s_m, std::nullopt) << i;
  EXPECT_EQ((*got)[3].path_s_m, rows[3].path_s_m);
}

TEST_F(TelemetryTest, RedeliveredSamplesAreStoredOnceKeepingTheFirst) {
  std::vector<TelemetryRow> first;
  for (int seq = 0; seq < 10; ++seq) first.push_back(Row(run_, seq));
  writer().Enqueue(first);
  std::vector<TelemetryRow> again(first.begin() + 5, first.end());
  for (TelemetryRow& row : again) row.x_m = -99;
  again.push_back(Row(run_, 10));
  writer().Enqueue(again);
  writer().Enqueue(first);
  ASSERT_TRUE(writer().Flush().ok());
  EXPECT_EQ(writer().RowsWritten(), 11);
  EXPECT_EQ(writer().RowsDropped(), 0);
  StatusOr<std::vector<TelemetryRow>> rows = store_->ReadTelemetry(run_, {});
  ASSERT_EQ(rows->size(), 11u);
  for (const TelemetryRow& row : *rows) EXPECT_NE(row.x_m, -99) << row.seq;
}

TEST_F(TelemetryTest, UnknownRunRowsAreDroppedAndTheRestOfTheBatchLands) {
  const int64_t other = AddRun(AddMission(AddField("other")));
  writer().Enqueue(
      {Row(run_, 0), Row(999, 0), Row(other, 0), Row(999, 1), Row(run_, 1), Row(run_, -1)});
  ASSERT_TRUE(writer().Flush().ok());
  EXPECT_EQ(writer().RowsWritten(), 3);
  EXPECT_EQ(writer().RowsDropped(), 3);  // two of run 999, one negative seq
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {})), (std::vector<int64_t>{0, 1}));
  EXPECT_EQ(Seqs(store_->ReadTelemetry(other, {})), (std::vector<int64_t>{0}));
  EXPECT_EQ(RawDb(options_.path).Int("SELECT count(*) FROM telemetry"), 3);
}

TEST_F(TelemetryTest, FlushCommitsEverythingQueuedBeforeIt) {
  for (int seq = 0; seq < 50; ++seq) writer().Enqueue({Row(run_, seq)});
  // Neither trigger has fired (10 minutes, 100,000 rows): nothing is in the file yet.
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 0);
  ASSERT_TRUE(writer().Flush().ok());
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 50);
  EXPECT_EQ(writer().RowsWritten(), 50);
  EXPECT_TRUE(writer().Flush().ok());  // nothing queued: returns at once
}

TEST_F(TelemetryTest, ConcurrentProducersAndFlushersLoseNothing) {
  std::vector<std::thread> producers;
  for (int t = 0; t < 4; ++t) {
    producers.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        std::vector<TelemetryRow> rows;
        for (int k = 0; k < 10; ++k) rows.push_back(Row(run_, t * 1000 + i * 10 + k));
        writer().Enqueue(std::move(rows));
        if (i % 10 == 0) {
          EXPECT_TRUE(writer().Flush().ok());
        }
      }
    });
  }
  for (std::thread& producer : producers) producer.join();
  ASSERT_TRUE(writer().Flush().ok());
  EXPECT_EQ(writer().RowsWritten(), 2000);
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 2000);
}

TEST_F(TelemetryTest, FullBatchCommitsWithoutFlushAndNamesItsMissions) {
  options_.telemetry_batch_rows = 10;
  Reopen();
  CommitWatcher watcher(writer());
  const int64_t other = AddRun(AddMission(AddField("other")));
  std::vector<TelemetryRow> rows;
  for (int seq = 0; seq < 5; ++seq) rows.push_back(Row(run_, seq));
  for (int seq = 0; seq < 5; ++seq) rows.push_back(Row(other, seq));
  rows.push_back(Row(999, 0));  // dropped: not named by the callback
  writer().Enqueue(std::move(rows));
  ASSERT_TRUE(watcher.WaitFor(run_));
  ASSERT_TRUE(watcher.WaitFor(other));
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 5);
  EXPECT_EQ(store_->SummarizeTelemetry(other)->count, 5);
  EXPECT_EQ(watcher.Committed(), (std::set<int64_t>{run_, other}));
}

TEST_F(TelemetryTest, OldRowsCommitWhenTheIntervalElapses) {
  options_.telemetry_flush_interval_ms = 20;
  Reopen();
  CommitWatcher watcher(writer());
  writer().Enqueue({Row(run_, 0)});
  ASSERT_TRUE(watcher.WaitFor(run_));
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 1);
}

TEST_F(TelemetryTest, ClosingTheStoreWritesWhatIsQueued) {
  for (int seq = 0; seq < 30; ++seq) writer().Enqueue({Row(run_, seq)});
  Reopen();
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->count, 30);
}

TEST_F(TelemetryTest, ReadHonoursAfterSeqLimitAndEvery) {
  std::vector<TelemetryRow> rows;
  for (int seq = 0; seq < 100; ++seq) rows.push_back(Row(run_, 99 - seq));  // any order
  writer().Enqueue(std::move(rows));
  ASSERT_TRUE(writer().Flush().ok());

  EXPECT_EQ(store_->ReadTelemetry(run_, {})->size(), 100u);
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {-1, 3, 1})), (std::vector<int64_t>{0, 1, 2}));
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {95, 10, 1})), (std::vector<int64_t>{96, 97, 98, 99}));
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {-1, 1000, 25})),
            (std::vector<int64_t>{0, 25, 50, 75}));
  EXPECT_EQ(Seqs(store_->ReadTelemetry(run_, {25, 2, 25})), (std::vector<int64_t>{50, 75}));
  EXPECT_TRUE(store_->ReadTelemetry(run_, {99, 10, 1})->empty());
  EXPECT_EQ(store_->ReadTelemetry(run_, {-1, 10, 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store_->ReadTelemetry(run_, {-1, 0, 1}).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(TelemetryTest, SummaryWithoutSamples) {
  StatusOr<TelemetrySummary> s = store_->SummarizeTelemetry(run_);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->count, 0);
  EXPECT_EQ(s->min_seq, -1);
  EXPECT_EQ(s->max_seq, -1);
  EXPECT_EQ(s->contiguous_seq, -1);
  EXPECT_EQ(s->missing, 0);
}

TEST_F(TelemetryTest, SummaryOfAContiguousRun) {
  StoreSeqs({0, 1, 2, 3, 4});
  StatusOr<TelemetrySummary> s = store_->SummarizeTelemetry(run_);
  EXPECT_EQ(s->count, 5);
  EXPECT_EQ(s->min_seq, 0);
  EXPECT_EQ(s->max_seq, 4);
  EXPECT_EQ(s->contiguous_seq, 4);
  EXPECT_EQ(s->missing, 0);
}

TEST_F(TelemetryTest, SummaryFindsTheFirstGap) {
  StoreSeqs({0, 1, 2, 5, 6, 9});
  StatusOr<TelemetrySummary> s = store_->SummarizeTelemetry(run_);
  EXPECT_EQ(s->count, 6);
  EXPECT_EQ(s->min_seq, 0);
  EXPECT_EQ(s->max_seq, 9);
  EXPECT_EQ(s->contiguous_seq, 2);
  EXPECT_EQ(s->missing, 4);  // 3, 4, 7, 8
}

TEST_F(TelemetryTest, SummaryWithoutSeqZero) {
  StoreSeqs({3, 4, 6});
  StatusOr<TelemetrySummary> s = store_->SummarizeTelemetry(run_);
  EXPECT_EQ(s->count, 3);
  EXPECT_EQ(s->min_seq, 3);
  EXPECT_EQ(s->max_seq, 6);
  EXPECT_EQ(s->contiguous_seq, -1);
  EXPECT_EQ(s->missing, 4);  // 0, 1, 2, 5
}

TEST_F(TelemetryTest, SummaryIsPerMission) {
  const int64_t other = AddRun(AddMission(AddField("other")));
  writer().Enqueue({Row(other, 0), Row(other, 1), Row(other, 2)});
  StoreSeqs({0, 2});
  EXPECT_EQ(store_->SummarizeTelemetry(run_)->contiguous_seq, 0);
  EXPECT_EQ(store_->SummarizeTelemetry(other)->contiguous_seq, 2);
}

}  // namespace
}  // namespace furrow::storage
