#pragma once
#include <filesystem>
#include <memory>
#include <mutex>
#include <vector>

#include "storage/sqlite.hpp"

namespace artslam::storage {

// The store's concurrency model (docs/storage.md): one writer connection, used by one thread at a time
// (a mutex), and any number of reader connections, one per concurrent reader, kept for reuse. In WAL
// mode readers see the last committed state and never block the writer nor each other, so region
// queries run in parallel with uploads. Write transactions are BEGIN IMMEDIATE on the single writer:
// inside the process they never contend; other processes on the same file wait up to the busy timeout.
class ConnectionPool {
 public:
  // Opens (or creates) the store: storage/store_open.hpp.
  ConnectionPool(const std::filesystem::path& path, bool create_if_missing, int busy_timeout_ms);

  // The writer, held exclusively until the lease is destroyed.
  class WriteLease {
   public:
    Database& db() { return *db_; }
    Database* operator->() { return db_; }

   private:
    friend class ConnectionPool;
    WriteLease(std::mutex& m, Database* db) : lock_(m), db_(db) {}
    std::unique_lock<std::mutex> lock_;
    Database* db_;
  };
  WriteLease writer();

  // A reader connection (query_only), returned to the pool when the lease is destroyed.
  class ReadLease {
   public:
    ~ReadLease();
    ReadLease(ReadLease&& o) noexcept : pool_(o.pool_), db_(std::move(o.db_)) {}
    ReadLease(const ReadLease&) = delete;
    ReadLease& operator=(const ReadLease&) = delete;
    Database& db() { return *db_; }
    Database* operator->() { return db_.get(); }

   private:
    friend class ConnectionPool;
    ReadLease(const ConnectionPool* pool, std::unique_ptr<Database> db) : pool_(pool), db_(std::move(db)) {}
    const ConnectionPool* pool_;
    std::unique_ptr<Database> db_;
  };
  ReadLease reader() const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int busy_timeout_ms_;
  std::mutex write_mutex_;
  std::unique_ptr<Database> writer_;
  mutable std::mutex readers_mutex_;
  mutable std::vector<std::unique_ptr<Database>> idle_readers_;
};

}  // namespace artslam::storage
