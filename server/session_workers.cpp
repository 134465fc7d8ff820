#include "server/session_workers.hpp"

#include <algorithm>

#include "storage/map_optimizer.hpp"

namespace artslam::server {

SessionWorkers::SessionWorkers(storage::MapStore& store, RunnerFactory factory, WorkerOptions options, Logger& log)
    : store_(store), factory_(std::move(factory)), options_(options), log_(log) {
  alive_ = static_cast<std::size_t>(options_.threads);
  for (int i = 0; i < options_.threads; ++i) threads_.emplace_back([this] { work(); });
  poller_ = std::thread([this] { poll(); });
}

SessionWorkers::~SessionWorkers() {
  if (!stop(std::chrono::hours(24))) return;  // unreachable in practice: joined below
}

void SessionWorkers::enqueue_locked(storage::SessionId id, Slot& slot) {
  if (slot.leaving) return;
  if (slot.running) {
    slot.again = true;  // the worker re-queues it when its turn ends
    return;
  }
  if (slot.queued) return;
  slot.queued = true;
  ready_.push_back(id);
  wake_.notify_one();
}

void SessionWorkers::notify(storage::SessionId session) {
  std::lock_guard lock(mutex_);
  if (stopping_) return;
  enqueue_locked(session, slots_[session]);
}

bool SessionWorkers::forget(storage::SessionId session, std::chrono::milliseconds bound) {
  std::unique_ptr<SessionRunner> runner;
  {
    std::unique_lock lock(mutex_);
    // A turn is a few scans: waiting for it spares the client a retry (a restart resumes sessions still
    // receiving, so one may be stepped just when it is deleted).
    const auto it = slots_.find(session);
    if (it == slots_.end()) return true;
    Slot& slot = it->second;  // std::map: stays valid while the lock is let go, as only a forget erases it
    if (slot.leaving) return false;  // another delete of it waits already
    slot.leaving = true;
    if (!idle_.wait_for(lock, bound, [&] { return !slot.running; })) {
      slot.leaving = false;
      enqueue_locked(session, slot);  // whatever the turn left for later
      return false;
    }
    runner = std::move(slot.runner);
    if (slot.queued) ready_.erase(std::find(ready_.begin(), ready_.end(), session));
    slots_.erase(it);
  }
  return true;  // the runner goes here, outside the lock
}

std::size_t SessionWorkers::resume_unfinished() {
  std::size_t n = 0;
  for (const auto state : {storage::SessionState::kProcessing, storage::SessionState::kReceiving})
    for (const auto& s : store_.list_sessions(state)) {
      notify(s.id);
      ++n;
    }
  return n;
}

std::optional<storage::SessionProgress> SessionWorkers::progress(storage::SessionId session) const {
  std::lock_guard lock(mutex_);
  const auto it = slots_.find(session);
  if (it == slots_.end()) return std::nullopt;
  return it->second.last;
}

WorkerStats SessionWorkers::stats() const {
  std::lock_guard lock(mutex_);
  WorkerStats s = totals_;
  s.queued = ready_.size();
  s.running = running_;
  // A slot being stepped is its worker's, runner included (turn() sets it unlocked): counted as held.
  for (const auto& [_, slot] : slots_) s.held += slot.running || slot.runner != nullptr;
  return s;
}

std::vector<std::unique_ptr<SessionRunner>> SessionWorkers::release_locked() {
  std::vector<std::unique_ptr<SessionRunner>> out;
  const auto now = std::chrono::steady_clock::now();
  const auto limit = std::chrono::seconds(options_.idle_release_s);
  std::vector<std::pair<std::chrono::steady_clock::time_point, Slot*>> idle;
  std::size_t held = 0;
  for (auto& [_, slot] : slots_) {
    if (slot.running) {  // its worker's: its runner is not read here (TSan)
      ++held;
      continue;
    }
    if (!slot.runner) continue;
    ++held;
    if (!slot.running && !slot.queued && slot.idle_since) idle.emplace_back(*slot.idle_since, &slot);
  }
  std::sort(idle.begin(), idle.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [since, slot] : idle) {
    if (now - since < limit && held <= static_cast<std::size_t>(options_.max_held)) break;
    // Its lease is not renewed without a runner and runs out: another process may then take the session.
    out.push_back(std::move(slot->runner));
    slot->idle_since.reset();
    --held;
  }
  totals_.released += out.size();
  return out;
}

void SessionWorkers::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (map_work_ && !map_running_ && !stopping_) {
      map_work_ = false;
      map_running_ = true;
      lock.unlock();
      run_map_optimizations();
      lock.lock();
      map_running_ = false;
      idle_.notify_all();
      continue;
    }
    // Woken by work, or every second to let go of pipelines idle too long.
    if (!wake_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_ || !ready_.empty(); })) {
      auto released = release_locked();
      if (!released.empty()) {
        lock.unlock();
        released.clear();  // a pipeline's threads are joined here, outside the lock
        lock.lock();
      }
      continue;
    }
    if (stopping_) break;
    const storage::SessionId id = ready_.front();
    ready_.pop_front();
    Slot& slot = slots_[id];  // std::map: references stay valid while other slots come and go
    slot.queued = false;
    slot.running = true;
    slot.again = false;
    ++running_;
    lock.unlock();
    turn(id, slot);
    lock.lock();
    --running_;
    slot.running = false;
    std::unique_ptr<SessionRunner> lost;
    if (slot.lost) {  // the lease went to another process during the turn (or the turn finished the session)
      if (slot.runner) {
        log_.warn("session " + std::to_string(id) + ": its lease went to another process during a turn; letting it go");
        lost = std::move(slot.runner);
        slot.again = false;
        ++totals_.leases_lost;
      }
      slot.lost = false;
    }
    if (slot.again && !stopping_) enqueue_locked(id, slot);
    auto released = release_locked();
    if (lost) released.push_back(std::move(lost));
    idle_.notify_all();
    if (!released.empty()) {
      lock.unlock();
      released.clear();
      lock.lock();
    }
  }
  --alive_;
  idle_.notify_all();
}

void SessionWorkers::poll() {
  using Clock = std::chrono::steady_clock;
  const auto renew_every = std::chrono::duration<double>(options_.lease_s / 3.0);
  auto last_renewal = Clock::now();
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    poll_wake_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms));
    if (stopping_) break;
    // Held sessions: their leases are renewed here, those being stepped included (a turn that finishes a
    // session — the final optimisation, the products — may outlast the lease); idle ones are stepped again
    // (their scans may have come to another process).
    std::vector<storage::SessionId> held, idle;
    for (auto& [id, slot] : slots_) {
      if (slot.leaving || (!slot.running && !slot.runner)) continue;
      held.push_back(id);
      if (!slot.running && !slot.queued && slot.idle_since) idle.push_back(id);
    }
    const bool renew = Clock::now() - last_renewal >= renew_every;
    lock.unlock();
    std::vector<storage::SessionId> lost, claimable;
    try {
      if (renew) {
        for (const auto id : held)
          if (!store_.claim_session(id, options_.owner, options_.lease_s)) lost.push_back(id);
        last_renewal = Clock::now();
      }
      claimable = store_.unclaimed_sessions();
      if (!store_.runnable_map_optimizations().empty()) {
        std::lock_guard map_lock(mutex_);
        map_work_ = true;
        wake_.notify_one();
      }
    } catch (const std::exception& e) {
      log_.warn(std::string("lease poll: ") + e.what());  // the store is away for a moment: next poll
    }
    std::vector<std::unique_ptr<SessionRunner>> dropped;
    lock.lock();
    if (renew) totals_.renewals += held.size() - lost.size();
    for (const auto id : lost) {
      const auto it = slots_.find(id);
      if (it == slots_.end()) continue;
      if (it->second.running) {
        it->second.lost = true;  // its runner goes when the turn ends
        continue;
      }
      log_.warn("session " + std::to_string(id) + ": its lease went to another process; letting it go");
      dropped.push_back(std::move(it->second.runner));
      ++totals_.leases_lost;
    }
    if (!stopping_) {
      for (const auto id : idle) enqueue_locked(id, slots_[id]);
      // Sessions nobody holds, as many as this process has room to hold (the others are left to other processes).
      std::size_t room = held.size() < static_cast<std::size_t>(options_.max_held) ? options_.max_held - held.size() : 0;
      for (const auto id : claimable) {
        if (room == 0) break;
        Slot& slot = slots_[id];
        if (slot.runner || slot.running || slot.queued) continue;
        enqueue_locked(id, slot);
        --room;
      }
    }
    if (!dropped.empty()) {
      lock.unlock();
      dropped.clear();  // pipelines' threads are joined outside the lock
      lock.lock();
    }
  }
}

void SessionWorkers::run_map_optimizations() {
  try {
    for (const auto& r : storage::run_pending_map_optimizations(store_)) {
      {
        std::lock_guard lock(mutex_);
        ++totals_.map_optimizations;
      }
      const std::string what = "map " + std::to_string(r.map) + ": map-level optimisation " + std::to_string(r.id) +
                               " (session " + std::to_string(r.session) + " joined) ";
      if (r.state == storage::MapOptimizationState::kDone)
        log_.info(what + "done: " + std::to_string(r.sessions) + " sessions, " + std::to_string(r.free_keyframes) +
                  " keyframes optimised, " + std::to_string(r.fixed_keyframes) + " held, " +
                  std::to_string(static_cast<int>(r.ms)) + " ms, largest move " + std::to_string(r.max_shift) + " m");
      else
        log_.warn(what + std::string(storage::to_string(r.state)) + ": " + r.error);
    }
  } catch (const std::exception& e) {
    log_.warn(std::string("map-level optimisation: ") + e.what() + " (retried at the next poll)");
  }
}

// A runner's failure fails its session (when it is not past processing already).
void SessionWorkers::record_failure(storage::SessionId id, const std::string& message) {
  try {
    const auto info = store_.get_session(id);
    if (info.state == storage::SessionState::kReceiving || info.state == storage::SessionState::kProcessing)
      store_.transition(id, storage::SessionState::kFailed, message);
  } catch (const std::exception& e) {
    log_.error("session " + std::to_string(id) + ": could not record the failure: " + e.what());
  }
}

// A turn's end when the session is not this process's (any more): its runner goes, it is not queued again.
void SessionWorkers::let_go(Slot& slot, bool claim_refused) {
  std::unique_ptr<SessionRunner> gone = std::move(slot.runner);
  {
    std::lock_guard lock(mutex_);
    totals_.claims_refused += claim_refused;
    if (gone) ++totals_.leases_lost;
    slot.again = false;
    slot.idle_since.reset();
  }
  // `gone` is destroyed here, unlocked: a pipeline's threads are joined.
}

// One turn of a session, outside the lock: the runner is this worker's alone while `running` is set.
void SessionWorkers::turn(storage::SessionId id, Slot& slot) {
  std::size_t processed = 0;
  bool finished = false, failed = false;
  // The lease first: a turn runs only while this process holds the session (renewed by every turn).
  try {
    if (!store_.claim_session(id, options_.owner, options_.lease_s)) {
      let_go(slot, true);  // another process's now, or finished
      return;
    }
  } catch (const std::exception& e) {
    log_.warn("session " + std::to_string(id) + ": cannot claim it now (" + e.what() + "); the poll retries");
    return;
  }
  try {
    if (!slot.runner) {
      // A session past processing has nothing for a pipeline (a late notify, a resumed list gone stale).
      const auto state = store_.get_session(id).state;
      if (state == storage::SessionState::kDone || state == storage::SessionState::kFailed) return;
      slot.runner = factory_(id);
    }
    processed = slot.runner->step(static_cast<std::size_t>(options_.scans_per_step));
    if (processed == 0 && slot.runner->ready_to_finish()) {
      log_.info("session " + std::to_string(id) + ": every scan processed; finishing (final optimisation, map products)");
      slot.runner->finish();
      finished = true;
    }
  } catch (const storage::StoreError& e) {
    if (e.code() != storage::StoreErrc::kLeaseLost) {
      failed = true;
      log_.error("session " + std::to_string(id) + " failed: " + e.what());
      record_failure(id, e.what());
    } else {  // another process maps it now: our runner goes, the session is theirs
      log_.warn("session " + std::to_string(id) + ": " + e.what());
      let_go(slot, false);
      return;
    }
  } catch (const std::exception& e) {
    failed = true;
    log_.error("session " + std::to_string(id) + " failed: " + e.what());
    record_failure(id, e.what());
  }
  std::optional<storage::SessionProgress> progress;
  if (slot.runner && !failed) {
    try {
      progress = slot.runner->progress();
    } catch (const std::exception&) {
    }
  }
  std::lock_guard lock(mutex_);
  if (progress) slot.last = progress;
  ++totals_.steps;
  totals_.scans_processed += processed;
  if (finished || failed) {
    try {
      store_.release_session(id, options_.owner);
    } catch (const std::exception&) {
      // a done or failed session is claimed by nobody; the lease row only waits for its expiry
    }
    slot.runner.reset();  // its memory goes; the store holds the results
    slot.again = false;
    finished ? ++totals_.finished : ++totals_.failed;
    if (finished) {
      log_.info("session " + std::to_string(id) + ": done");
      map_work_ = true;  // it may have joined its map: a worker runs the map-level optimisation it asked for
      wake_.notify_one();
    }
  } else if (processed > 0) {
    slot.again = true;  // more may be pending: back of the queue, so other sessions get their turn
    slot.idle_since.reset();
  } else if (!slot.idle_since) {
    slot.idle_since = std::chrono::steady_clock::now();  // waiting for its next scan
  }
}

bool SessionWorkers::stop(std::chrono::milliseconds bound) {
  std::unique_lock lock(mutex_);
  stopping_ = true;
  ready_.clear();
  wake_.notify_all();
  poll_wake_.notify_all();
  const bool all = idle_.wait_for(lock, bound, [this] { return alive_ == 0; });
  lock.unlock();
  if (all) {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
    if (poller_.joinable()) poller_.join();
    // A clean stop gives the leases back: a restart, or another process, takes the sessions over at once.
    for (const auto& [id, slot] : slots_) {
      if (!slot.runner) continue;
      try {
        store_.release_session(id, options_.owner);
      } catch (const std::exception&) {
        // the lease runs out by itself
      }
    }
  }
  return all;
}

}  // namespace artslam::server
