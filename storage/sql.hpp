#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/store_error.hpp"

namespace artslam::storage {

// The two SQL engines a map store runs on. The repositories speak one SQL to both; the few statements that
// differ (the spatial index of keyframe bounds, an expression index) ask the connection which it is.
enum class SqlDialect { kSqlite, kPostgres };

// A prepared statement: the only way this project runs SQL with values (DESIGN §6). No string building,
// every value goes through bind(). Placeholders are `?` (numbered in order) or `?N`. Binds are 1-based,
// columns 0-based. A statement is used by one thread at a time, as its connection is.
class SqlStatement {
 public:
  virtual ~SqlStatement() = default;

  virtual SqlStatement& bind(int index, std::int64_t value) = 0;
  SqlStatement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  virtual SqlStatement& bind(int index, double value) = 0;
  virtual SqlStatement& bind(int index, std::string_view text) = 0;
  virtual SqlStatement& bind_blob(int index, const void* data, std::size_t bytes) = 0;
  SqlStatement& bind_blob(int index, std::span<const std::uint8_t> bytes) {
    return bind_blob(index, bytes.data(), bytes.size());
  }
  virtual SqlStatement& bind_null(int index) = 0;  // an unbound parameter is NULL as well

  // Returns true while a row is available; false when done. Throws StoreError on error.
  virtual bool step() = 0;
  // Runs a statement that returns no row (or ignores its rows).
  virtual void run() = 0;
  // Ends the execution and clears the bindings.
  virtual void reset() = 0;

  virtual std::int64_t column_int(int index) const = 0;
  virtual double column_double(int index) const = 0;
  virtual std::string column_text(int index) const = 0;
  std::vector<std::uint8_t> column_blob(int index) const {
    const auto v = column_blob_view(index);
    return {v.begin(), v.end()};
  }
  // Valid until the next step/reset: no copy of large blobs (clouds).
  virtual std::span<const std::uint8_t> column_blob_view(int index) const = 0;
  virtual bool column_is_null(int index) const = 0;
};

// A statement from a connection's cache, reset (bindings cleared) when this goes out of scope, so a
// half-read SELECT never holds a snapshot or a result open.
class CachedStatement {
 public:
  explicit CachedStatement(SqlStatement& s) : s_(&s) {}
  ~CachedStatement() { s_->reset(); }
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  SqlStatement* operator->() const { return s_; }
  SqlStatement& operator*() const { return *s_; }

 private:
  SqlStatement* s_;
};

// One connection to a store's database, used by one thread at a time (storage/connection_pool.hpp hands
// them out).
class SqlConnection {
 public:
  virtual ~SqlConnection() = default;
  virtual SqlDialect dialect() const = 0;
  // The statement for this SQL text, prepared once per connection and kept.
  virtual CachedStatement cached(std::string_view sql) = 0;
  // For fixed text only (no values): DDL, pragmas, transaction control.
  virtual void exec_script(std::string_view sql) = 0;
  // Rows changed by the last statement run on this connection.
  virtual int changes() const = 0;
  // Transactions (Transaction, ReadTransaction below). A write transaction takes the engine's write lock at
  // once where it has one (SQLite: BEGIN IMMEDIATE), so it never fails half-way on a lock upgrade; a read
  // transaction is one consistent snapshot.
  virtual void begin(bool write) = 0;
  virtual void commit() = 0;
  virtual void rollback() noexcept = 0;
  bool in_write_transaction() const { return writing_; }

 protected:
  bool writing_ = false;  // kept by implementations of begin/commit/rollback
};

// RAII write transaction: commits on commit(), rolls back if destroyed before.
class Transaction {
 public:
  explicit Transaction(SqlConnection& db) : db_(db) { db_.begin(true); }
  ~Transaction() {
    if (open_) db_.rollback();
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit() {
    db_.commit();
    open_ = false;
  }

 private:
  SqlConnection& db_;
  bool open_ = true;
};

// RAII read transaction: one consistent snapshot for several SELECTs (readers never block the writer).
class ReadTransaction {
 public:
  explicit ReadTransaction(SqlConnection& db) : db_(db) { db_.begin(false); }
  ~ReadTransaction() { db_.rollback(); }  // nothing was written; this only ends the snapshot
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;

 private:
  SqlConnection& db_;
};

}  // namespace artslam::storage
