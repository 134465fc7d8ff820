#include "storage/connection_pool.hpp"

#include "storage/store_open.hpp"

namespace artslam::storage {

namespace {
constexpr std::size_t kMaxIdleReaders = 8;  // more concurrent readers still work; extras close after use
}

ConnectionPool::ConnectionPool(const std::filesystem::path& path, bool create_if_missing, int busy_timeout_ms)
    : path_(path), busy_timeout_ms_(busy_timeout_ms), writer_(open_store(path, create_if_missing, busy_timeout_ms)) {}

ConnectionPool::WriteLease ConnectionPool::writer() { return WriteLease(write_mutex_, writer_.get()); }

ConnectionPool::ReadLease ConnectionPool::reader() const {
  {
    std::lock_guard lock(readers_mutex_);
    if (!idle_readers_.empty()) {
      auto db = std::move(idle_readers_.back());
      idle_readers_.pop_back();
      return ReadLease(this, std::move(db));
    }
  }
  auto db = std::make_unique<Database>(path_.string(), OpenMode::kExisting, busy_timeout_ms_);
  db->exec_script("PRAGMA query_only = ON");
  return ReadLease(this, std::move(db));
}

ConnectionPool::ReadLease::~ReadLease() {
  if (!db_) return;
  std::lock_guard lock(pool_->readers_mutex_);
  if (pool_->idle_readers_.size() < kMaxIdleReaders) pool_->idle_readers_.push_back(std::move(db_));
}

}  // namespace artslam::storage
