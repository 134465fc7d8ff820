#include "storage/connection_pool.hpp"

namespace artslam::storage {

namespace {
constexpr std::size_t kMaxIdleReaders = 8;  // more concurrent readers still work; extras close after use
}

ConnectionPool::ConnectionPool(std::unique_ptr<SqlConnection> writer, Opener open_reader)
    : open_reader_(std::move(open_reader)), writer_(std::move(writer)) {}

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
  return ReadLease(this, open_reader_());
}

ConnectionPool::ReadLease::~ReadLease() {
  if (!db_) return;
  std::lock_guard lock(pool_->readers_mutex_);
  if (pool_->idle_readers_.size() < kMaxIdleReaders) pool_->idle_readers_.push_back(std::move(db_));
}

}  // namespace artslam::storage
