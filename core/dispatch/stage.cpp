#include "core/dispatch/stage.hpp"

#include <stdexcept>

namespace artslam {

StageBase::StageBase(Executor& executor, std::string name, std::size_t workers)
    : executor_(executor), name_(std::move(name)), workers_(workers) {
  if (workers_ == 0) throw std::invalid_argument("stage '" + name_ + "': needs at least one worker");
}

StageBase::~StageBase() = default;

void StageBase::start() {
  try {
    if (executor_.mode() == ExecutionMode::kThreaded) {
      for (std::size_t i = 0; i < workers_; ++i) threads_.emplace_back([this] { worker_loop(); });
    }
    executor_.attach(*this);
  } catch (...) {
    stop_workers();  // the destructor will not run: the stage was never fully built
    throw;
  }
}

void StageBase::finish() {
  // Draining everything, not just this stage, keeps the other stages' items from being stranded
  // and leaves no worker running while the pipeline is being torn down.
  try {
    executor_.drain();
  } catch (const DispatchError&) {
    // Still listed in executor.errors(); a destructor must not throw.
  }
  executor_.detach(*this);
  stop_workers();  // no-op after drain(), kept for stages of an executor that failed to drain
}

void StageBase::stop_workers() {
  close_queue();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

void StageBase::record(std::chrono::steady_clock::duration took, std::optional<std::string> error) {
  {
    std::lock_guard lock(stats_mutex_);
    ++processed_;
    if (error) ++failed_;
    durations_ms_.push_back(std::chrono::duration<double, std::milli>(took).count());
  }
  // Last: once the executor hears of it, drain() may return and stats must already be complete.
  executor_.on_done(name_, std::move(error));
}

StageStats StageBase::stats() const {
  StageStats stats;
  stats.name = name_;
  stats.max_queue_depth = max_queue_depth();
  std::lock_guard lock(stats_mutex_);
  stats.processed = processed_;
  stats.failed = failed_;
  stats.durations_ms = durations_ms_;
  return stats;
}

}  // namespace artslam
