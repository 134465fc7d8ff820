#pragma once
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/dispatch/stage_stats.hpp"

namespace artslam {

class StageBase;

enum class ExecutionMode {
  kThreaded,    // every stage runs its core on its own worker threads
  kSequential,  // no threads: run_until_idle() runs every core on the calling thread, deterministically
};

// A core threw; what() was "message".
struct StageError {
  std::string stage;
  std::string message;
};

// Thrown by Executor::run_until_idle() and drain() when a core threw; the message names the stage.
class DispatchError : public std::runtime_error {
 public:
  DispatchError(std::string stage, const std::string& message);
  const std::string& stage() const { return stage_; }

 private:
  std::string stage_;
};

// Runs the stages of one pipeline, threaded or sequentially (see ExecutionMode). Stages register
// themselves on construction; the executor must outlive them, so declare it first. Call drain()
// before tearing a pipeline down: destroying a stage drains too, but by then the subscriptions
// declared after it are gone and their results go nowhere.
//
// A core that throws does not stop its stage: the error is recorded, the stage goes on with its next
// item (one bad scan must not end a drive), and the next run_until_idle() or drain() rethrows it.
class Executor {
 public:
  explicit Executor(ExecutionMode mode);
  ~Executor();  // drain()s; errors are not thrown from here but stay in errors()
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  ExecutionMode mode() const { return mode_; }

  // Returns once every queue is empty and no core is running, counting items that cores push into
  // other stages meanwhile. Sequential mode does the work here: it pumps the stages in registration
  // order, one item each per round, on the calling thread. Threaded mode just waits.
  // Throws DispatchError for the first core error not reported yet. Not to be called from a core.
  void run_until_idle();

  // run_until_idle(), then stops the workers. Final: later pushes throw std::logic_error. Nothing
  // pushed before drain() is lost. Rethrows like run_until_idle(), after stopping.
  void drain();

  // Every core error so far, in the order they happened.
  std::vector<StageError> errors() const;
  // One entry per stage, in registration order.
  std::vector<StageStats> stats() const;

 private:
  friend class StageBase;
  void attach(StageBase& stage);
  void detach(StageBase& stage);
  void on_push(const std::string& stage);
  void on_done(const std::string& stage, std::optional<std::string> error);
  void pump();
  void rethrow_new_error();

  const ExecutionMode mode_;
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::vector<StageBase*> stages_;
  std::size_t pending_ = 0;  // items pushed whose core call has not returned yet
  bool stopped_ = false;
  std::vector<StageError> errors_;
  std::size_t reported_ = 0;  // errors_[0, reported_) were already thrown
  std::mutex drain_mutex_;    // one drain at a time: it joins threads
};

}  // namespace artslam
