#pragma once
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/pipeline/backend.hpp"
#include "storage/map_store.hpp"

namespace artslam::storage {

struct SessionProgress {
  SessionState state = SessionState::kReceiving;
  std::uint64_t scans_received = 0, scans_processed = 0, keyframes = 0, loops = 0, gps_fixes_used = 0;
  std::uint64_t cross_session_loops = 0;  // of them, to keyframes of the map's earlier sessions
  double scans_per_s = 0;  // processing rate of this processor so far
  std::string error;
};

// Runs ART-SLAM on one session of the store as its scans arrive (DESIGN §2: the recorder that persists a
// pipeline run and resumes it, shared by the server and the CLI). Scans are taken from the inbox in seq order;
// a missing seq is waited for. After every step the results (frame poses, keyframes, edges, optimised poses,
// the front-end state) are written in one transaction, so a processor built on the same session after a crash
// or a restart continues where the last acknowledged step ended, and in sequential mode ends with the same
// trajectory as an uninterrupted run. Not thread safe: one processor per session, one caller at a time.
class SessionProcessor {
 public:
  // The config is the session's snapshot (SessionInfo::config). Loads what was processed before (resume).
  // With a lease owner, every write is fenced by that owner's lease (ResultBatch::lease_owner): once another
  // process holds the session, step() and finish() throw StoreError kLeaseLost, write nothing and leave the
  // session's state to its new holder.
  SessionProcessor(MapStore& store, SessionId session, std::string lease_owner = "");
  ~SessionProcessor();
  SessionProcessor(const SessionProcessor&) = delete;
  SessionProcessor& operator=(const SessionProcessor&) = delete;

  // Processes up to max_scans pending scans (state receiving or processing); returns how many it processed
  // (0: nothing contiguous is pending).
  std::size_t step(std::size_t max_scans = std::numeric_limits<std::size_t>::max());
  // Whether every scan the session will get is processed: the session is processing (the upload finished)
  // and nothing is pending.
  bool ready_to_finish() const;
  // The final optimisation, the optimised poses stored, the session moved to done; the map products
  // (core/map/map_products.hpp) written into products_dir when given. On an error the session is moved to
  // failed with the message, and the error rethrown.
  void finish(const std::optional<std::filesystem::path>& products_dir = std::nullopt);

  SessionProgress progress() const;
  // After finish(): the graph's χ² per edge kind and how the GPS and IMU were used (report.json's graph, gps).
  std::map<EdgeKind, Chi2> chi2() const;
  GpsUsage gps_usage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace artslam::storage
