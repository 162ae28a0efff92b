// Telemetry insert rate: through the Store's TelemetryWriter (Enqueue 100-row batches, Flush at
// the end of each iteration) against a bare SQLite batched insert of the same rows into the same
// schema with the same pragmas, in the same run, both on a file in a temporary directory.
//
// Run: furrow_bench --benchmark_filter=Telemetry
// Goal: the store at least 100,000 samples/s and at least a third of the bare rate.
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "storage/store.h"

namespace furrow::storage {
namespace {

constexpr int kEnqueueRows = 100;  // rows per Enqueue, as a robot's ingest would hand them
constexpr int kRowsPerIteration = 10000;

class BenchDir {
 public:
  BenchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "furrow-bench-XXXXXX");
    path_ = mkdtemp(pattern.data());
  }
  ~BenchDir() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

TelemetryRow Sample(int64_t run_id, int64_t seq) {
  TelemetryRow row;
  row.run_id = run_id;
  row.seq = seq;
  row.t_s = 0.02 * static_cast<double>(seq);
  row.x_m = 0.012 * static_cast<double>(seq % 5000);
  row.y_m = 0.3 * static_cast<double>(seq / 5000);
  row.heading_rad = 0.01;
  row.speed_mps = 0.6;
  row.lateral_error_m = 0.004;
  row.heading_error_rad = -0.002;
  row.segment = static_cast<int>(seq / 5000);
  return row;
}

// A store on a fresh file with one field and one dispatched mission; its run's id is returned.
std::unique_ptr<Store> OpenStore(const std::string& path, int batch_rows, int64_t* run_id) {
  StoreOptions options;
  options.path = path;
  options.telemetry_batch_rows = batch_rows;
  StatusOr<std::unique_ptr<Store>> store = Store::Open(options);
  if (!store.ok()) return nullptr;
  FieldRecord field;
  field.name = "bench";
  field.field_json = "{}";
  StatusOr<InsertOutcome> f = (*store)->InsertField(field);
  MissionRecord mission;
  mission.field_id = f.ok() ? f->id : 0;
  StatusOr<InsertOutcome> m = (*store)->InsertMission(mission);
  if (!m.ok()) return nullptr;
  StatusOr<RunRecord> run = (*store)->CreateRun(m->id, RunStart{"bench"});
  if (!run.ok()) return nullptr;
  *run_id = run->id;
  return std::move(*store);
}

void BM_TelemetryStore(benchmark::State& state) {
  const int batch_rows = static_cast<int>(state.range(0));
  BenchDir dir;
  int64_t run_id = 0;
  std::unique_ptr<Store> store = OpenStore(dir.File("store.db"), batch_rows, &run_id);
  if (!store) {
    state.SkipWithError("cannot open the store");
    return;
  }
  TelemetryWriter& writer = store->telemetry_writer();
  int64_t seq = 0;
  for (auto _ : state) {
    for (int n = 0; n < kRowsPerIteration; n += kEnqueueRows) {
      std::vector<TelemetryRow> rows;
      rows.reserve(kEnqueueRows);
      for (int i = 0; i < kEnqueueRows; ++i) rows.push_back(Sample(run_id, seq++));
      writer.Enqueue(std::move(rows));
    }
    if (!writer.Flush().ok()) state.SkipWithError("flush failed");
  }
  if (writer.RowsWritten() != seq) state.SkipWithError("rows were lost");
  state.SetItemsProcessed(state.iterations() * kRowsPerIteration);
}
// Argument: telemetry_batch_rows (rows per transaction); 2000 is the default.
BENCHMARK(BM_TelemetryStore)->Arg(2000)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same schema (created by the store, then closed), the same pragmas, a plain prepared INSERT
// inside BEGIN IMMEDIATE / COMMIT batches of state.range(0) rows.
void BM_TelemetryBareSqlite(benchmark::State& state) {
  const int batch_rows = static_cast<int>(state.range(0));
  BenchDir dir;
  const std::string path = dir.File("bare.db");
  int64_t run_id = 0;
  if (!OpenStore(path, batch_rows, &run_id)) {
    state.SkipWithError("cannot create the schema");
    return;
  }
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db,
               "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON",
               nullptr, nullptr, nullptr);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db,
                     "INSERT INTO telemetry (run_id, seq, t_s, x_m, y_m, heading_rad, "
                     "speed_mps, lateral_error_m, heading_error_rad, segment) VALUES (?, ?, ?, ?, "
                     "?, ?, ?, ?, ?, ?)",
                     -1, &insert, nullptr);
  int64_t seq = 0;
  bool failed = false;
  for (auto _ : state) {
    for (int n = 0; n < kRowsPerIteration; n += batch_rows) {
      sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
      for (int i = 0; i < batch_rows && n + i < kRowsPerIteration; ++i) {
        const TelemetryRow row = Sample(run_id, seq++);
        sqlite3_bind_int64(insert, 1, row.run_id);
        sqlite3_bind_int64(insert, 2, row.seq);
        sqlite3_bind_double(insert, 3, row.t_s);
        sqlite3_bind_double(insert, 4, row.x_m);
        sqlite3_bind_double(insert, 5, row.y_m);
        sqlite3_bind_double(insert, 6, row.heading_rad);
        sqlite3_bind_double(insert, 7, row.speed_mps);
        sqlite3_bind_double(insert, 8, row.lateral_error_m);
        sqlite3_bind_double(insert, 9, row.heading_error_rad);
        sqlite3_bind_int(insert, 10, row.segment);
        failed |= sqlite3_step(insert) != SQLITE_DONE;
        sqlite3_reset(insert);
      }
      failed |= sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK;
    }
  }
  if (failed) state.SkipWithError(sqlite3_errmsg(db));
  sqlite3_finalize(insert);
  sqlite3_close(db);
  state.SetItemsProcessed(state.iterations() * kRowsPerIteration);
}
// 2000: the store's transaction size; 100: one transaction per Enqueue-sized batch.
BENCHMARK(BM_TelemetryBareSqlite)
    ->Arg(2000)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace furrow::storage
