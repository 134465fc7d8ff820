#pragma once
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "server/log.hpp"
#include "server/session_runner.hpp"

namespace artslam::server {

struct WorkerOptions {
  int threads = 2;           // sessions processed at once
  int scans_per_step = 5;    // a session's turn: at most this many scans, then the next session's
  // A session waiting for scans keeps its pipeline (and its memory) at most this long, and at most this many
  // pipelines are held at once (the longest idle goes first): a released session resumes from the store
  // when its scans come (issue 14, item 10).
  int idle_release_s = 60;
  int max_held = 8;
  // Several processes on one store (issue 16): a session is processed only under a lease in the store, held
  // by `owner` (this process's instance name; the same name after a restart takes its sessions back at once)
  // for lease_s of the database's clock and renewed every lease_s / 3. Every poll_ms the pool looks for
  // unfinished sessions nobody holds (a dead process's, after their lease ran out; uploads that came to another
  // process) and for scans that came to another process for the sessions it holds.
  std::string owner = "artslam";
  double lease_s = 10.0;
  int poll_ms = 1000;
};

struct WorkerStats {
  std::size_t queued = 0, running = 0, held = 0;  // sessions waiting for a worker, being stepped, with a runner
  std::uint64_t steps = 0, scans_processed = 0, finished = 0, failed = 0, released = 0;
  std::uint64_t claims_refused = 0, leases_lost = 0, renewals = 0;  // turns skipped: another process held the session
  std::uint64_t map_optimizations = 0;  // map-level optimisations run (storage/map_optimizer.hpp)
};

// The bounded pool that maps sessions as their scans arrive (issue 7): `threads` workers take sessions
// from a ready queue (each session in it at most once, so the queue is bounded by the sessions), give
// each a turn of at most scans_per_step scans, and put it back while it has work, so sessions share the
// workers round-robin. A session whose next seq has not arrived waits for notify(). Once its upload is
// finished and every scan processed, the worker calls finish(). A runner's failure fails its session.
// Nothing is lost by stopping: every step is persisted by the runner, and resume_unfinished() picks the
// sessions up again after a restart. A turn runs only while this process holds the session's lease
// (WorkerOptions), so processes sharing a store never process one session at once: each turn first claims
// (or renews) the lease, and a session whose lease is another's is skipped; its runner, if any, is dropped.
class SessionWorkers {
 public:
  SessionWorkers(storage::MapStore& store, RunnerFactory factory, WorkerOptions options, Logger& log);
  ~SessionWorkers();
  SessionWorkers(const SessionWorkers&) = delete;
  SessionWorkers& operator=(const SessionWorkers&) = delete;

  // There may be work for the session (a scan or its finish arrived).
  void notify(storage::SessionId session);
  // Lets go of the session (it is being deleted), waiting up to `bound` for a turn being stepped to end:
  // false if it is still being stepped then (retry).
  bool forget(storage::SessionId session, std::chrono::milliseconds bound = std::chrono::seconds(10));
  // Queues every receiving or processing session of the store (after a restart); returns how many.
  std::size_t resume_unfinished();
  // The progress last reported by the session's runner, if a worker holds it or held it last.
  std::optional<storage::SessionProgress> progress(storage::SessionId session) const;
  WorkerStats stats() const;

  // Starts no new turn and waits up to `bound` for the running ones; true if every worker stopped.
  // A session cut short resumes from its last persisted step at the next start.
  bool stop(std::chrono::milliseconds bound);

 private:
  struct Slot {
    std::unique_ptr<SessionRunner> runner;
    bool queued = false, running = false, again = false;
    bool leaving = false;  // being forgotten: no new turn
    bool lost = false;     // its lease was found another's during a turn: the runner goes after it
    std::optional<storage::SessionProgress> last;
    std::optional<std::chrono::steady_clock::time_point> idle_since;  // waiting for scans since
  };
  void work();
  void turn(storage::SessionId id, Slot& slot);
  void record_failure(storage::SessionId id, const std::string& message);
  void let_go(Slot& slot, bool claim_refused);
  // The poller: renews held leases, re-notifies held sessions waiting for scans, notifies claimable ones.
  void poll();
  void enqueue_locked(storage::SessionId id, Slot& slot);
  // Runs the store's runnable map-level optimisations (unlocked, on a worker: a session that finished asked for
  // one, or the poller found one left by a process that died).
  void run_map_optimizations();
  // Runners to drop (idle too long, or beyond max_held, longest idle first); destroyed by the caller, unlocked.
  std::vector<std::unique_ptr<SessionRunner>> release_locked();

  storage::MapStore& store_;
  RunnerFactory factory_;
  WorkerOptions options_;
  Logger& log_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<storage::SessionId> ready_;
  std::map<storage::SessionId, Slot> slots_;
  bool stopping_ = false;
  bool map_work_ = true;       // runnable map optimisations may exist (true at start: a crash may have left some)
  bool map_running_ = false;   // a worker runs them (one at a time per process)
  std::size_t running_ = 0, alive_ = 0;
  WorkerStats totals_;
  std::vector<std::thread> threads_;
  std::condition_variable poll_wake_;
  std::thread poller_;
};

}  // namespace artslam::server
