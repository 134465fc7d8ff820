#include "core/dispatch/executor.hpp"

#include <algorithm>

#include "core/dispatch/stage.hpp"

namespace artslam {

DispatchError::DispatchError(std::string stage, const std::string& message)
    : std::runtime_error(message), stage_(std::move(stage)) {}

Executor::Executor(ExecutionMode mode) : mode_(mode) {}

Executor::~Executor() {
  try {
    drain();
  } catch (const DispatchError&) {
    // Reported through errors(); a destructor must not throw.
  }
}

void Executor::run_until_idle() {
  if (mode_ == ExecutionMode::kSequential) {
    pump();
  } else {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return pending_ == 0; });
  }
  rethrow_new_error();
}

void Executor::drain() {
  std::lock_guard drain_lock(drain_mutex_);
  std::vector<StageBase*> stages;
  for (;;) {
    if (mode_ == ExecutionMode::kSequential) pump();
    std::unique_lock lock(mutex_);
    if (mode_ == ExecutionMode::kThreaded) idle_.wait(lock, [&] { return pending_ == 0; });
    // Checked and stopped under one lock, so no push can slip in between and be stranded.
    if (pending_ == 0) {
      stopped_ = true;
      stages = stages_;
      break;
    }
  }
  for (StageBase* stage : stages) stage->stop_workers();
  rethrow_new_error();
}

std::vector<StageError> Executor::errors() const {
  std::lock_guard lock(mutex_);
  return errors_;
}

std::vector<StageStats> Executor::stats() const {
  std::lock_guard lock(mutex_);
  std::vector<StageStats> out;
  out.reserve(stages_.size());
  for (const StageBase* stage : stages_) out.push_back(stage->stats());
  return out;
}

void Executor::attach(StageBase& stage) {
  std::lock_guard lock(mutex_);
  if (stopped_) throw std::logic_error("stage '" + stage.name() + "': executor already drained");
  stages_.push_back(&stage);
}

void Executor::detach(StageBase& stage) {
  std::lock_guard lock(mutex_);
  std::erase(stages_, &stage);
}

void Executor::on_push(const std::string& stage) {
  std::lock_guard lock(mutex_);
  if (stopped_) throw std::logic_error("stage '" + stage + "': push after drain()");
  ++pending_;
}

void Executor::on_done(const std::string& stage, std::optional<std::string> error) {
  std::unique_lock lock(mutex_);
  if (error) errors_.push_back({stage, std::move(*error)});
  if (--pending_ == 0) {
    lock.unlock();
    idle_.notify_all();
  }
}

void Executor::pump() {
  // Round-robin, one item per stage per round, in registration order: the same input always gives
  // the same sequence of core calls.
  for (bool busy = true; busy;) {
    std::vector<StageBase*> stages;
    {
      std::lock_guard lock(mutex_);
      stages = stages_;
    }
    busy = false;
    for (StageBase* stage : stages) busy = stage->run_one() || busy;
  }
}

void Executor::rethrow_new_error() {
  std::unique_lock lock(mutex_);
  if (reported_ == errors_.size()) return;
  const StageError first = errors_[reported_];
  const std::size_t more = errors_.size() - reported_ - 1;
  reported_ = errors_.size();
  lock.unlock();
  std::string message = "stage '" + first.stage + "' failed: " + first.message;
  if (more > 0) message += " (and " + std::to_string(more) + " more, see Executor::errors())";
  throw DispatchError(first.stage, message);
}

}  // namespace artslam
