// Shared by the storage tests: a fresh temporary directory per test, a store on a real file in it
// with a pinned clock, a raw SQLite connection to look at the file behind the store's back, and
// files at an older schema.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "../../storage/src/schema.h"
#include "../../storage/src/sqlite.h"
#include "storage/store.h"

namespace furrow::storage {

// Makes the database file `path` at schema `version`, as an older Furrow left it (the
// migration tests fill it, then open it with the store).
inline void MakeFileAtSchema(const std::string& path, int version) {
  StatusOr<std::unique_ptr<Connection>> connection =
      Connection::Open({path, true, false, false, 1000});
  ASSERT_TRUE(connection.ok()) << connection.status().ToString();
  StatusOr<int> migrated = Migrate(**connection, version);
  ASSERT_TRUE(migrated.ok()) << migrated.status().ToString();
  ASSERT_EQ(*migrated, version);
}

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "furrow-storage-XXXXXX");
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A raw connection; Text() and Int() return the first column of the first row ("" and -1 when
// there is no row).
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
  }
  ~RawDb() { sqlite3_close(db_); }
  sqlite3* db() const { return db_; }
  void Exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK)
        << sql << ": " << (error ? error : "");
    sqlite3_free(error);
  }
  std::string Text(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    std::string value;
    if (sqlite3_step(stmt) == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
      value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
    }
    sqlite3_finalize(stmt);
    return value;
  }
  int64_t Int(const std::string& sql) {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sql;
    int64_t value = -1;
    if (sqlite3_step(stmt) == SQLITE_ROW) value = sqlite3_column_int64(stmt, 0);
    sqlite3_finalize(stmt);
    return value;
  }

 private:
  sqlite3* db_ = nullptr;
};

inline constexpr int64_t kPinnedUnixMs = 1700000000000;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.path = dir_.File("furrow.db");
    options_.now_unix_ms = [this] { return now_unix_ms_.load(); };
    Reopen();
  }

  void Reopen() {
    store_.reset();
    StatusOr<std::unique_ptr<Store>> store = Store::Open(options_);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(*store);
  }

  int64_t AddField(const std::string& name = "north") {
    FieldRecord field;
    field.name = name;
    field.field_json = R"({"name":")" + name + R"(","boundary":[[0,0],[10,0],[10,10]]})";
    StatusOr<InsertOutcome> outcome = store_->InsertField(field);
    EXPECT_TRUE(outcome.ok()) << outcome.status().ToString();
    return outcome.ok() ? outcome->id : 0;
  }

  int64_t AddMission(int64_t field_id, const std::string& document = R"({"path":[]})") {
    MissionRecord mission;
    mission.field_id = field_id;
    mission.request_json = R"({"field_id":)" + std::to_string(field_id) + "}";
    mission.document = document;
    StatusOr<InsertOutcome> outcome = store_->InsertMission(mission);
    EXPECT_TRUE(outcome.ok()) << outcome.status().ToString();
    return outcome.ok() ? outcome->id : 0;
  }

  // Dispatches the mission to `robot_id`: its new run's id.
  int64_t AddRun(int64_t mission_id, const std::string& robot_id = "r1") {
    StatusOr<RunRecord> run = store_->CreateRun(mission_id, RunStart{robot_id});
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    return run.ok() ? run->id : 0;
  }

  static TelemetryRow Row(int64_t run_id, int64_t seq) {
    TelemetryRow row;
    row.run_id = run_id;
    row.seq = seq;
    row.t_s = 0.02 * static_cast<double>(seq);
    row.x_m = 1.5 + static_cast<double>(seq);
    row.y_m = -2.25;
    row.heading_rad = 0.125;
    row.speed_mps = 0.6;
    row.lateral_error_m = 0.01;
    row.heading_error_rad = -0.002;
    row.segment = static_cast<int>(seq / 10);
    row.path_s_m = 0.012 * static_cast<double>(seq);
    return row;
  }

  TempDir dir_;
  StoreOptions options_;
  std::atomic<int64_t> now_unix_ms_{kPinnedUnixMs};
  std::unique_ptr<Store> store_;
};

}  // namespace furrow::storage
