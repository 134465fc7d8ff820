#include "storage/connection_pool.hpp"

namespace artslam::storage {

namespace {
constexpr std::size_t kMaxIdleReaders = 8;  // more concurrent readers still work; extras close after use
}

ConnectionPool::ConnectionPool(std::unique_ptr<SqlConnection> writer, Opener open_reader, Opener open_writer,
                               std::size_t max_writers)
    : open_reader_(std::move(open_reader)), open_writer_(std::move(open_writer)),
      max_writers_(open_writer_ ? std::max<std::size_t>(1, max_writers) : 1) {
  idle_writers_.push_back(writer.get());
  writers_.push_back(std::move(writer));
}

ConnectionPool::WriteLease ConnectionPool::writer() {
  std::unique_lock lock(write_mutex_);
  if (idle_writers_.empty() && writers_.size() + opening_ < max_writers_) {
    ++opening_;
    lock.unlock();
    std::unique_ptr<SqlConnection> db;
    try {
      db = open_writer_();  // connecting takes a while: not under the lock
    } catch (...) {
      lock.lock();
      --opening_;
      throw;
    }
    lock.lock();
    --opening_;
    writers_.push_back(std::move(db));
    return WriteLease(this, writers_.back().get());
  }
  writer_free_.wait(lock, [&] { return !idle_writers_.empty(); });
  SqlConnection* db = idle_writers_.back();
  idle_writers_.pop_back();
  return WriteLease(this, db);
}

ConnectionPool::WriteLease::~WriteLease() {
  if (!db_) return;
  {
    std::lock_guard lock(pool_->write_mutex_);
    pool_->idle_writers_.push_back(db_);
  }
  pool_->writer_free_.notify_one();
}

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
