// The store on a small tmpfs filled by a filler file: writes and telemetry batches fail with
// kResourceExhausted ("disk full: ..."), nothing of them is kept, reads keep working, the
// telemetry writer goes on, and everything works again once the filler is gone; opening the
// store on a full disk (SQLITE_IOERR_SHMSIZE, an I/O error rather than SQLITE_FULL) says so too.
// Needs mount(2) (root or CAP_SYS_ADMIN), skipped otherwise.
#include <atomic>
#include <mutex>
#include <utility>
#include <vector>

#include "storage/errors.h"
#include "storage_fixture.h"
#include "support/fault_support.h"

namespace furrow::storage {
namespace {

constexpr int64_t kTmpfsBytes = 4 << 20;

void ExpectDiskFull(const Status& status) {
  EXPECT_EQ(status.code(), StatusCode::kResourceExhausted) << status.ToString();
  EXPECT_EQ(status.message().rfind("disk full: ", 0), 0u) << status.message();
}

class FullDiskStoreTest : public StoreTest {
 protected:
  void SetUp() override {
    StatusOr<std::unique_ptr<testing::SmallTmpfs>> fs = testing::SmallTmpfs::Mount(kTmpfsBytes);
    if (!fs.ok()) GTEST_SKIP() << fs.status().message();
    fs_ = std::move(fs).value();
    options_.path = fs_->path() + "/furrow.db";
    options_.now_unix_ms = [this] { return now_unix_ms_.load(); };
    Reopen();
  }
  void TearDown() override {
    store_.reset();
    fs_.reset();
  }

  std::vector<TelemetryRow> Rows(int64_t run_id, int64_t first, int64_t count) {
    std::vector<TelemetryRow> rows;
    for (int64_t seq = first; seq < first + count; ++seq) rows.push_back(Row(run_id, seq));
    return rows;
  }

  std::unique_ptr<testing::SmallTmpfs> fs_;
};

TEST_F(FullDiskStoreTest, WritesFailReadsWorkAndTheStoreRecoversWhenSpaceReturns) {
  const int64_t field = AddField("kept");
  const int64_t mission = AddMission(field);
  const int64_t run = AddRun(mission);
  TelemetryWriter& writer = store_->telemetry_writer();
  std::atomic<int> commits{0};
  writer.SetCommitCallback([&](int64_t, int64_t) { ++commits; });
  std::mutex failures_mu;
  std::vector<std::pair<StatusCode, int64_t>> failures;  // code, rows
  writer.SetFailureCallback([&](const Status& status, int64_t rows) {
    std::lock_guard<std::mutex> lock(failures_mu);
    failures.emplace_back(status.code(), rows);
  });
  writer.Enqueue(Rows(run, 0, 100));
  ASSERT_TRUE(writer.Flush().ok());
  ASSERT_EQ(commits, 1);
  const IdempotencyClaim claim{"POST /v1/fields", "key-1", "hash-1"};

  ASSERT_TRUE(fs_->Fill(0).ok());
  // Smallest writes first: a refused write leaves WAL room only for smaller ones.
  FieldRecord refused;
  refused.name = "refused";
  refused.field_json = "{}";
  ExpectDiskFull(store_->InsertField(refused).status());
  ExpectDiskFull(store_->UpdateMissionStatus(mission, MissionStatus::kCancelled).status());
  ExpectDiskFull(store_->InsertToken("refused", Role::kViewer, "hash").status());
  ExpectDiskFull(store_->InsertField(refused, &claim).status());
  // A batch that cannot be stored is dropped whole, is not reported as committed (so nothing
  // acknowledges it), and the writer thread goes on.
  constexpr int64_t kFullBatchRows = 2000;
  writer.Enqueue(Rows(run, 100, kFullBatchRows));
  ExpectDiskFull(writer.Flush());
  EXPECT_EQ(commits, 1);
  EXPECT_EQ(writer.RowsWritten(), 100);
  EXPECT_EQ(writer.RowsDropped(), kFullBatchRows);
  {
    // Each failed batch is reported with its rows, all of them together the refused ones.
    std::lock_guard<std::mutex> lock(failures_mu);
    int64_t reported = 0;
    for (const auto& [code, rows] : failures) {
      EXPECT_EQ(code, StatusCode::kResourceExhausted);
      reported += rows;
    }
    EXPECT_FALSE(failures.empty());
    EXPECT_EQ(reported, kFullBatchRows);
  }

  EXPECT_TRUE(store_->GetField(field).ok());
  EXPECT_EQ(store_->ListFields({})->size(), 1u);
  EXPECT_EQ(store_->GetMission(mission)->status, MissionStatus::kDispatched);
  EXPECT_EQ(store_->SummarizeTelemetry(run)->count, 100);
  EXPECT_FALSE(store_->LookupIdempotency(claim.scope, claim.key)->has_value());

  fs_->Unfill();
  EXPECT_TRUE(store_->InsertField(refused).ok());
  StatusOr<InsertOutcome> keyed = store_->InsertField(refused, &claim);
  ASSERT_TRUE(keyed.ok()) << keyed.status().ToString();
  EXPECT_FALSE(keyed->replayed);
  // The robot re-sends the batch; every row is stored once.
  writer.Enqueue(Rows(run, 100, kFullBatchRows));
  writer.Enqueue(Rows(run, 0, 100 + kFullBatchRows));
  ASSERT_TRUE(writer.Flush().ok());
  EXPECT_GE(commits, 2);
  EXPECT_EQ(writer.RowsWritten(), 100 + kFullBatchRows);
  StatusOr<TelemetrySummary> summary = store_->SummarizeTelemetry(run);
  EXPECT_EQ(summary->count, 100 + kFullBatchRows);
  EXPECT_EQ(summary->contiguous_seq, 100 + kFullBatchRows - 1);

  store_.reset();
  EXPECT_EQ(RawDb(options_.path).Text("PRAGMA integrity_check"), "ok");
}

TEST_F(FullDiskStoreTest, OpeningOnAFullDiskSaysTheDiskIsFull) {
  const int64_t field = AddField("kept");
  store_.reset();  // the last connection's close removes the WAL and its index
  ASSERT_TRUE(fs_->Fill(0).ok());
  // The WAL index cannot be created: SQLite reports SQLITE_IOERR_SHMSIZE, not SQLITE_FULL.
  StatusOr<std::unique_ptr<Store>> full = Store::Open(options_);
  ASSERT_FALSE(full.ok());
  ExpectDiskFull(full.status());

  fs_->Unfill();
  Reopen();
  EXPECT_EQ(store_->GetField(field)->name, "kept");
}

}  // namespace
}  // namespace furrow::storage
