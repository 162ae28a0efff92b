// The SQLite layer: error mapping on real SQLite failures, rollback of unfinished transactions,
// the statement cache.
#include "../../storage/src/sqlite.h"

#include "storage/errors.h"
#include "storage_fixture.h"

namespace furrow::storage {
namespace {

std::unique_ptr<Connection> OpenConnection(const std::string& path) {
  StatusOr<std::unique_ptr<Connection>> connection =
      Connection::Open({path, true, false, false, 1000});
  EXPECT_TRUE(connection.ok()) << connection.status().ToString();
  return connection.ok() ? std::move(*connection) : nullptr;
}

TEST(Sqlite, FullDatabaseIsResourceExhausted) {
  TempDir dir;
  std::unique_ptr<Connection> c = OpenConnection(dir.File("full.db"));
  ASSERT_TRUE(c->Exec("CREATE TABLE blobs (b BLOB)").ok());
  // max_page_count makes SQLite report SQLITE_FULL exactly as a full disk does.
  ASSERT_TRUE(c->Exec("PRAGMA max_page_count = 8").ok());
  StatusOr<Statement> insert = c->Prepare("INSERT INTO blobs VALUES (zeroblob(?1))");
  ASSERT_TRUE(insert.ok());
  insert->Bind(1, 1 << 20);
  const Status status = insert->Run();
  EXPECT_EQ(status.code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(status.message().rfind("disk full: ", 0), 0u) << status.message();
}

TEST(Sqlite, LockedPastBusyTimeoutIsUnavailable) {
  TempDir dir;
  std::unique_ptr<Connection> holder = OpenConnection(dir.File("x.db"));
  ASSERT_TRUE(holder->Exec("PRAGMA journal_mode = WAL; CREATE TABLE t (x INTEGER)").ok());
  ASSERT_TRUE(holder->Exec("BEGIN IMMEDIATE").ok());
  StatusOr<std::unique_ptr<Connection>> waiter =
      Connection::Open({dir.File("x.db"), false, false, false, 20});
  ASSERT_TRUE(waiter.ok()) << waiter.status().ToString();
  const Status status = (*waiter)->Exec("BEGIN IMMEDIATE");
  EXPECT_EQ(status.code(), StatusCode::kUnavailable) << status.ToString();
  EXPECT_NE(status.message().find("database is locked"), std::string::npos) << status.message();
  ASSERT_TRUE(holder->Exec("COMMIT").ok());
  EXPECT_TRUE((*waiter)->Exec("BEGIN IMMEDIATE; COMMIT").ok());
}

TEST(Sqlite, OtherFailuresAreInternalWithSqlitesMessage) {
  TempDir dir;
  std::unique_ptr<Connection> c = OpenConnection(dir.File("x.db"));
  const Status status = c->Prepare("SELECT * FROM no_such_table").status();
  EXPECT_EQ(status.code(), StatusCode::kInternal);
  EXPECT_NE(status.message().find("no such table: no_such_table"), std::string::npos)
      << status.message();
}

TEST(Sqlite, TransactionRollsBackUnlessCommitted) {
  TempDir dir;
  std::unique_ptr<Connection> c = OpenConnection(dir.File("x.db"));
  ASSERT_TRUE(c->Exec("CREATE TABLE t (x INTEGER)").ok());
  {
    Transaction tx(*c);
    ASSERT_TRUE(tx.Begin(Transaction::Kind::kWrite).ok());
    ASSERT_TRUE(c->Exec("INSERT INTO t VALUES (1)").ok());
  }
  EXPECT_EQ(*c->QueryText("SELECT count(*) FROM t"), "0");
  {
    Transaction tx(*c);
    ASSERT_TRUE(tx.Begin(Transaction::Kind::kWrite).ok());
    ASSERT_TRUE(c->Exec("INSERT INTO t VALUES (2)").ok());
    ASSERT_TRUE(tx.Commit().ok());
  }
  EXPECT_EQ(*c->QueryText("SELECT group_concat(x) FROM t"), "2");
}

TEST(Sqlite, CachedStatementIsResetBetweenUses) {
  TempDir dir;
  std::unique_ptr<Connection> c = OpenConnection(dir.File("x.db"));
  ASSERT_TRUE(c->Exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)").ok());
  const std::string sql = "SELECT x FROM t WHERE x >= ?1 ORDER BY x";
  {
    StatusOr<Statement> stmt = c->Prepare(sql);
    stmt->Bind(1, 2);
    ASSERT_TRUE(*stmt->Step());
    EXPECT_EQ(stmt->Int(0), 2);
  }  // abandoned mid-result: the cache must hand it out fresh
  StatusOr<Statement> stmt = c->Prepare(sql);
  stmt->Bind(1, 1);
  ASSERT_TRUE(*stmt->Step());
  EXPECT_EQ(stmt->Int(0), 1);
  ASSERT_TRUE(*stmt->Step());
  ASSERT_TRUE(*stmt->Step());
  EXPECT_FALSE(*stmt->Step());
}

}  // namespace
}  // namespace furrow::storage
