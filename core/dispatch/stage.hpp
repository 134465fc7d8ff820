#pragma once
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/dispatch/dispatch_queue.hpp"
#include "core/dispatch/executor.hpp"
#include "core/dispatch/stage_stats.hpp"

namespace artslam {

// The part of a stage the executor drives, independent of the item type: workers, timing, errors.
class StageBase {
 public:
  StageBase(const StageBase&) = delete;
  StageBase& operator=(const StageBase&) = delete;

  const std::string& name() const { return name_; }
  std::size_t workers() const { return workers_; }
  StageStats stats() const;

 protected:
  StageBase(Executor& executor, std::string name, std::size_t workers);
  ~StageBase();

  // The concrete stage calls start() once fully built and finish() first thing in its destructor,
  // so that no worker ever sees a half-built or half-destroyed stage.
  void start();
  void finish();

  // Counts an item in before it enters the queue; throws std::logic_error once the executor drained.
  void admit() { executor_.on_push(name_); }

  // Runs one core call: times it, catches what it throws, accounts for it.
  template <class F>
  void run(F&& core_call) {
    const auto begin = std::chrono::steady_clock::now();
    std::optional<std::string> error;
    try {
      core_call();
    } catch (const std::exception& e) {
      error = e.what();
    } catch (...) {
      error = "unknown exception";
    }
    record(std::chrono::steady_clock::now() - begin, std::move(error));
  }

 private:
  friend class Executor;
  virtual bool run_one() = 0;  // sequential mode: process one queued item; false if none
  virtual void worker_loop() = 0;
  virtual void close_queue() = 0;
  virtual std::size_t max_queue_depth() const = 0;

  void stop_workers();
  void record(std::chrono::steady_clock::duration took, std::optional<std::string> error);

  Executor& executor_;
  const std::string name_;
  const std::size_t workers_;
  std::vector<std::thread> threads_;
  mutable std::mutex stats_mutex_;
  std::uint64_t processed_ = 0;
  std::uint64_t failed_ = 0;
  std::vector<double> durations_ms_;
};

// One module's core behind its dispatch queue (paper §II-B). push() is the observer side: it only
// enqueues. The core takes one item at a time; with workers == 1 items are processed in FIFO order,
// with more they are processed in parallel (for cores where order does not matter). In sequential
// mode `workers` and `capacity` are ignored: one thread cannot wait for room it must make itself.
// A core publishes results through Notifiers it owns; declare the stage after them (destroying a
// stage drains the whole executor, and its core must still work then).
template <class In>
class Stage final : public StageBase {
 public:
  using Core = std::function<void(const std::shared_ptr<const In>&)>;

  // capacity == 0: unbounded queue; otherwise push() blocks while the queue is full.
  Stage(Executor& executor, std::string name, std::size_t workers, Core core, std::size_t capacity = 0)
      : StageBase(executor, std::move(name), workers),
        core_(std::move(core)),
        queue_(executor.mode() == ExecutionMode::kSequential ? 0 : capacity) {
    start();
  }
  ~Stage() { finish(); }

  void push(std::shared_ptr<const In> item) {
    admit();
    // Queues close only in drain(), after which admit() refuses, so this always succeeds.
    queue_.push(std::move(item));
  }

  std::size_t queue_size() const { return queue_.size(); }

 private:
  bool run_one() override {
    auto item = queue_.try_pop();
    if (!item) return false;
    run([&] { core_(*item); });
    return true;
  }
  void worker_loop() override {
    while (auto item = queue_.pop()) run([&] { core_(*item); });
  }
  void close_queue() override { queue_.close(); }
  std::size_t max_queue_depth() const override { return queue_.max_depth(); }

  const Core core_;
  DispatchQueue<In> queue_;
};

}  // namespace artslam
