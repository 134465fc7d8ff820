#pragma once
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "storage/sql.hpp"

namespace artslam::storage {

// The store's concurrency model inside one process (docs/storage.md): one writer connection, used by one
// thread at a time (a mutex), and any number of reader connections, one per concurrent reader, kept for
// reuse. Readers see the last committed state and never block the writer nor each other (SQLite's WAL,
// PostgreSQL's MVCC), so region queries run in parallel with uploads. Other processes on the same database
// are the engine's business: SQLite's file lock, PostgreSQL's row locks.
class ConnectionPool {
 public:
  using Opener = std::function<std::unique_ptr<SqlConnection>()>;
  // `writer`: the store's writer connection, opened and migrated; `open_reader` opens one more reader.
  ConnectionPool(std::unique_ptr<SqlConnection> writer, Opener open_reader);

  // The writer, held exclusively until the lease is destroyed.
  class WriteLease {
   public:
    SqlConnection& db() { return *db_; }
    SqlConnection* operator->() { return db_; }

   private:
    friend class ConnectionPool;
    WriteLease(std::mutex& m, SqlConnection* db) : lock_(m), db_(db) {}
    std::unique_lock<std::mutex> lock_;
    SqlConnection* db_;
  };
  WriteLease writer();

  // A reader connection, returned to the pool when the lease is destroyed.
  class ReadLease {
   public:
    ~ReadLease();
    ReadLease(ReadLease&& o) noexcept : pool_(o.pool_), db_(std::move(o.db_)) {}
    ReadLease(const ReadLease&) = delete;
    ReadLease& operator=(const ReadLease&) = delete;
    SqlConnection& db() { return *db_; }
    SqlConnection* operator->() { return db_.get(); }

   private:
    friend class ConnectionPool;
    ReadLease(const ConnectionPool* pool, std::unique_ptr<SqlConnection> db) : pool_(pool), db_(std::move(db)) {}
    const ConnectionPool* pool_;
    std::unique_ptr<SqlConnection> db_;
  };
  ReadLease reader() const;

 private:
  Opener open_reader_;
  std::mutex write_mutex_;
  std::unique_ptr<SqlConnection> writer_;
  mutable std::mutex readers_mutex_;
  mutable std::vector<std::unique_ptr<SqlConnection>> idle_readers_;
};

}  // namespace artslam::storage
