// SqliteStore: the Store of store.h on one SQLite file — a write connection behind a mutex, a
// pool of query-only read connections, and the telemetry writer's own connection.
//
// Contract: as store.h. Private so that tests can reach the diagnostics below.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sqlite.h"
#include "storage/store.h"
#include "telemetry_writer.h"

namespace furrow::storage {

class SqliteStore final : public Store {
 public:
  static StatusOr<std::unique_ptr<SqliteStore>> Create(const StoreOptions& options);
  ~SqliteStore() override = default;

  // The value of `PRAGMA <name>` on every connection: writer, telemetry writer, then each
  // reader (waits until no read is running).
  StatusOr<std::vector<std::string>> PragmaOnEachConnection(const std::string& name);

  int SchemaVersion() const override { return schema_version_; }
  int64_t DatabaseSizeBytes() const override;
  Status Backup(const std::string& path) override;

  StatusOr<InsertOutcome> InsertField(FieldRecord record, const IdempotencyClaim* claim) override;
  StatusOr<InsertOutcome> InsertFields(std::vector<FieldRecord> records,
                                       const IdempotencyClaim* claim) override;
  StatusOr<FieldRecord> GetField(int64_t id) override;
  StatusOr<std::vector<FieldRecord>> ListFields(const ListQuery& query) override;
  Status DeleteField(int64_t id) override;

  StatusOr<InsertOutcome> InsertMission(MissionRecord record,
                                        const IdempotencyClaim* claim) override;
  StatusOr<MissionRecord> GetMission(int64_t id) override;
  StatusOr<std::vector<MissionRecord>> ListMissions(const MissionFilter& filter,
                                                    const ListQuery& query) override;
  StatusOr<MissionRecord> UpdateMissionStatus(int64_t id, MissionStatus to,
                                              std::string_view robot_id) override;

  StatusOr<RunRecord> CreateRun(int64_t mission_id, const RunStart& start) override;
  StatusOr<RunRecord> GetRun(int64_t run_id) override;
  StatusOr<std::vector<RunRecord>> ListRuns(int64_t mission_id) override;
  StatusOr<RunRecord> UpdateRunStatus(int64_t run_id, MissionStatus to) override;
  Status SetRunReport(int64_t run_id, std::string report_json,
                      int64_t covered_sample_count) override;

  StatusOr<std::optional<InsertOutcome>> LookupIdempotency(std::string_view scope,
                                                           std::string_view key) override;

  Status UpsertRobot(const RobotRecord& record) override;
  StatusOr<RobotRecord> GetRobot(std::string_view id) override;
  StatusOr<std::vector<RobotRecord>> ListRobots() override;

  StatusOr<TokenRecord> InsertToken(std::string name, Role role, std::string hash) override;
  StatusOr<TokenRecord> FindTokenByHash(std::string_view hash) override;
  StatusOr<std::vector<TokenRecord>> ListTokens() override;
  Status DeleteToken(int64_t id) override;
  StatusOr<int64_t> CountTokens() override;

  Status InsertSession(const SessionRecord& session) override;
  StatusOr<SessionRecord> FindSessionByHash(std::string_view hash) override;
  Status DeleteSession(std::string_view hash) override;

  TelemetryWriter& telemetry_writer() override { return *telemetry_; }
  StatusOr<std::vector<TelemetryRow>> ReadTelemetry(int64_t run_id,
                                                    const TelemetryQuery& query) override;
  StatusOr<TelemetrySummary> SummarizeTelemetry(int64_t run_id) override;
  StatusOr<MissionEventRecord> AppendMissionEvent(MissionEventRecord record) override;
  StatusOr<std::vector<MissionEventRecord>> ListMissionEvents(int64_t mission_id) override;

 private:
  SqliteStore(const StoreOptions& options, int schema_version, std::unique_ptr<Connection> writer,
              std::vector<std::unique_ptr<Connection>> readers,
              std::unique_ptr<SqliteTelemetryWriter> telemetry);

  // Runs fn(connection) inside BEGIN IMMEDIATE on the write connection; commits when fn
  // succeeds, rolls back otherwise.
  template <typename Fn>
  auto Write(Fn&& fn) -> decltype(fn(std::declval<Connection&>()));
  // Runs fn(connection) on a leased read connection inside one read transaction (a consistent
  // snapshot across the statements of fn).
  template <typename Fn>
  auto Read(Fn&& fn) -> decltype(fn(std::declval<Connection&>()));
  Connection* LeaseReader();
  void ReturnReader(Connection* reader);

  const StoreOptions options_;
  const int schema_version_;

  std::mutex write_mu_;
  const std::unique_ptr<Connection> writer_;

  std::mutex readers_mu_;
  std::condition_variable reader_free_cv_;
  const std::vector<std::unique_ptr<Connection>> readers_;
  std::vector<Connection*> free_readers_;

  // Last: destroyed first, so that its final flush runs while the file is still open by all.
  const std::unique_ptr<SqliteTelemetryWriter> telemetry_;
};

}  // namespace furrow::storage
