#include <gtest/gtest.h>

#include <filesystem>

#include "core/temp_dir.hpp"
#include "storage/sqlite.hpp"

using artslam::storage::Database;
using artslam::storage::StoreError;
using artslam::storage::Transaction;

namespace {
// A database file in a folder of its own, removed with it (WAL and SHM files too).
struct TempDb {
  explicit TempDb(const char* name) : path((dir / (std::string(name) + ".db")).string()) {}
  artslam::test::TempDir dir;
  std::string path;
};
}  // namespace

TEST(Sqlite, OpensInWalModeWithForeignKeys) {
  TempDb file("wal");
  Database db(file.path);
  auto mode = db.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.column_text(0), "wal");
  auto fk = db.prepare("PRAGMA foreign_keys");
  ASSERT_TRUE(fk.step());
  EXPECT_EQ(fk.column_int(0), 1);
}

TEST(Sqlite, BoundValuesAreNeverInterpretedAsSql) {
  TempDb file("bind");
  Database db(file.path);
  db.exec_script("CREATE TABLE t (name TEXT, value REAL, data BLOB)");
  const std::string hostile = "x'); DROP TABLE t; --";
  const std::uint8_t bytes[] = {0, 1, 2, 255};
  db.prepare("INSERT INTO t VALUES (?, ?, ?)").bind(1, hostile).bind(2, 2.5).bind_blob(3, bytes, 4).step();
  auto q = db.prepare("SELECT name, value, data FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_text(0), hostile);
  EXPECT_DOUBLE_EQ(q.column_double(1), 2.5);
  EXPECT_EQ(q.column_blob(2), std::vector<std::uint8_t>({0, 1, 2, 255}));
  EXPECT_FALSE(q.step());
}

TEST(Sqlite, TransactionRollsBackUnlessCommitted) {
  TempDb file("tx");
  Database db(file.path);
  db.exec_script("CREATE TABLE t (v INTEGER)");
  {
    Transaction tx(db);
    db.prepare("INSERT INTO t VALUES (?)").bind(1, std::int64_t{1}).step();
  }  // destroyed without commit
  {
    Transaction tx(db);
    db.prepare("INSERT INTO t VALUES (?)").bind(1, std::int64_t{2}).step();
    tx.commit();
  }
  auto q = db.prepare("SELECT group_concat(v) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_text(0), "2");
}

TEST(Sqlite, ErrorsNameTheStatement) {
  TempDb file("err");
  Database db(file.path);
  try {
    db.prepare("SELECT * FROM missing_table");
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_table"), std::string::npos);
  }
}

TEST(Sqlite, UnopenablePathIsAClearError) {
  EXPECT_THROW(Database("/nonexistent-dir/x/y.db"), StoreError);
}

TEST(Sqlite, CachedStatementsArePreparedOnceAndResetAfterUse) {
  TempDb file("cache");
  Database db(file.path);
  db.exec_script("CREATE TABLE t (v INTEGER); INSERT INTO t VALUES (1), (2), (3)");
  const artslam::storage::SqlStatement* first = nullptr;
  {
    auto q = db.cached("SELECT v FROM t ORDER BY v");
    first = &*q;
    ASSERT_TRUE(q->step());
    ASSERT_TRUE(q->step());  // left half-read
  }
  auto q = db.cached("SELECT v FROM t ORDER BY v");
  EXPECT_EQ(&*q, first);
  ASSERT_TRUE(q->step());
  EXPECT_EQ(q->column_int(0), 1) << "the cached statement starts over";
}

TEST(Sqlite, AnEmptyBlobIsABlobNotNull) {
  TempDb file("blob");
  Database db(file.path);
  db.exec_script("CREATE TABLE t (b BLOB NOT NULL)");
  const std::vector<std::uint8_t> empty;
  db.prepare("INSERT INTO t VALUES (?)").bind_blob(1, empty).run();
  auto q = db.prepare("SELECT typeof(b), length(b) FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_text(0), "blob");
  EXPECT_EQ(q.column_int(1), 0);
}
