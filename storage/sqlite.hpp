#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/store_error.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace artslam::storage {

// A prepared statement. The only way this project runs SQL with values (DESIGN §6): no string
// building, every value goes through bind().
class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;

  // Binding is 1-based, as in SQLite.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind_blob(int index, const void* data, std::size_t bytes);
  Statement& bind_blob(int index, std::span<const std::uint8_t> bytes) {
    return bind_blob(index, bytes.data(), bytes.size());
  }
  Statement& bind_null(int index);

  // Returns true while a row is available; false when done. Throws on error.
  bool step();
  // Runs a statement that returns no row (or ignores its rows).
  void run();
  void reset();

  std::int64_t column_int(int index) const;
  double column_double(int index) const;
  std::string column_text(int index) const;
  std::vector<std::uint8_t> column_blob(int index) const;
  // Valid until the next step/reset: no copy of large blobs (clouds).
  std::span<const std::uint8_t> column_blob_view(int index) const;
  bool column_is_null(int index) const;

 private:
  [[noreturn]] void fail(const char* what) const;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

// A statement from a connection's cache, reset (bindings cleared) when this goes out of scope, so a
// half-read SELECT never keeps a WAL read snapshot open.
class CachedStatement {
 public:
  explicit CachedStatement(Statement& s) : s_(&s) {}
  ~CachedStatement() { s_->reset(); }
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  Statement* operator->() const { return s_; }
  Statement& operator*() const { return *s_; }

 private:
  Statement* s_;
};

// How a connection opens its file.
enum class OpenMode {
  kCreate,    // read-write, the file created if missing; WAL, synchronous=FULL, foreign keys on
  kExisting,  // the same, but the file must exist
  kReadOnly,  // nothing written (used to look at a file before trusting it)
};

// One connection, opened with the project's durability settings: WAL journal, synchronous=FULL
// (an acknowledged commit survives power loss), foreign keys on, a busy timeout.
// A connection is used by one thread at a time (storage/connection_pool.hpp hands them out).
class Database {
 public:
  explicit Database(const std::string& path, OpenMode mode = OpenMode::kCreate, int busy_timeout_ms = 5000);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  Statement prepare(std::string_view sql) const { return Statement(db_, sql); }
  // The statement for this SQL text, prepared once per connection and kept.
  CachedStatement cached(std::string_view sql);
  // For fixed schema text only (no values): DDL and pragmas.
  void exec_script(std::string_view sql);
  // The first column of the first row of a fixed query (pragmas), as an integer.
  std::int64_t query_int(std::string_view sql);
  std::int64_t last_insert_rowid() const;
  int changes() const;  // rows changed by the last statement
  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

// RAII write transaction (BEGIN IMMEDIATE: takes the write lock at once, so it never fails half-way
// on a lock upgrade): commits on commit(), rolls back if destroyed before.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool open_ = true;
};

// RAII read transaction: one consistent snapshot for several SELECTs (WAL readers never block the writer).
class ReadTransaction {
 public:
  explicit ReadTransaction(Database& db);
  ~ReadTransaction();
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  Database& db_;
};

}  // namespace artslam::storage
