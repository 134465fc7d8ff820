#pragma once
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>

namespace artslam {

// FIFO hand-over between an observer and a core (paper §II-B). It never drops an item: with a
// capacity set, push() waits for room (back-pressure) instead. Safe for many producers and consumers.
template <class T>
class DispatchQueue {
 public:
  using Item = std::shared_ptr<const T>;

  // capacity == 0: unbounded.
  explicit DispatchQueue(std::size_t capacity = 0) : capacity_(capacity) {}
  DispatchQueue(const DispatchQueue&) = delete;
  DispatchQueue& operator=(const DispatchQueue&) = delete;

  // Appends an item, waiting while a bounded queue is full. Returns false, without taking the item,
  // only if the queue is closed.
  bool push(Item item) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return closed_ || capacity_ == 0 || items_.size() < capacity_; });
    if (closed_) return false;
    items_.push_back(std::move(item));
    max_depth_ = std::max(max_depth_, items_.size());
    lock.unlock();
    not_empty_.notify_one();
    return true;
  }

  // Waits for the oldest item. Returns nullopt once the queue is closed and empty.
  std::optional<Item> pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return take(lock);
  }

  // The oldest item, or nullopt if the queue is empty right now.
  std::optional<Item> try_pop() {
    std::unique_lock lock(mutex_);
    return take(lock);
  }

  // Refuses further pushes and wakes every waiter; pop() still hands out what is left.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  std::size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  std::size_t capacity() const { return capacity_; }
  // The largest size the queue ever reached (for reporting).
  std::size_t max_depth() const {
    std::lock_guard lock(mutex_);
    return max_depth_;
  }

 private:
  std::optional<Item> take(std::unique_lock<std::mutex>& lock) {
    if (items_.empty()) return std::nullopt;
    Item item = std::move(items_.front());
    items_.pop_front();
    lock.unlock();
    if (capacity_ != 0) not_full_.notify_one();
    return item;
  }

  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<Item> items_;
  std::size_t max_depth_ = 0;
  bool closed_ = false;
};

}  // namespace artslam
