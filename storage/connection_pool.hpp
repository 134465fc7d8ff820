#pragma once
#include <condition_variable>
#include <functional>
#include <utility>
#include <memory>
#include <mutex>
#include <vector>

#include "storage/sql.hpp"

namespace artslam::storage {

// The store's concurrency model inside one process (docs/storage.md): writer connections, each used by one
// thread at a time, and any number of reader connections, one per concurrent reader, kept for reuse. Readers
// see the last committed state and never block the writers nor each other (SQLite's WAL, PostgreSQL's MVCC),
// so region queries run in parallel with uploads. SQLite has one writer (the file has one write lock anyway);
// PostgreSQL several, whose transactions run at once and take turns only on the rows they share (a session's,
// locked FOR UPDATE), as those of other processes do.
class ConnectionPool {
 public:
  using Opener = std::function<std::unique_ptr<SqlConnection>()>;
  // `writer`: the store's first writer connection, opened and migrated; `open_reader` opens one more reader;
  // `open_writer` one more writer, up to `max_writers` (none: the one writer).
  ConnectionPool(std::unique_ptr<SqlConnection> writer, Opener open_reader, Opener open_writer = {},
                 std::size_t max_writers = 1);

  // A writer, held exclusively until the lease is destroyed.
  class WriteLease {
   public:
    ~WriteLease();
    WriteLease(WriteLease&& o) noexcept : pool_(o.pool_), db_(std::exchange(o.db_, nullptr)) {}
    WriteLease(const WriteLease&) = delete;
    WriteLease& operator=(const WriteLease&) = delete;
    SqlConnection& db() { return *db_; }
    SqlConnection* operator->() { return db_; }

   private:
    friend class ConnectionPool;
    WriteLease(ConnectionPool* pool, SqlConnection* db) : pool_(pool), db_(db) {}
    ConnectionPool* pool_;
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
  Opener open_reader_, open_writer_;
  std::size_t max_writers_, opening_ = 0;
  std::mutex write_mutex_;
  std::condition_variable writer_free_;
  std::vector<std::unique_ptr<SqlConnection>> writers_;  // every writer opened
  std::vector<SqlConnection*> idle_writers_;
  mutable std::mutex readers_mutex_;
  mutable std::vector<std::unique_ptr<SqlConnection>> idle_readers_;
};

}  // namespace artslam::storage
