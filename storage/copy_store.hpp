#pragma once
#include <cstddef>
#include <functional>
#include <string>

#include "storage/map_store.hpp"

namespace artslam::storage {

struct CopyReport {
  std::size_t maps = 0, sessions = 0, scans = 0, gps_fixes = 0, imu_samples = 0, truth_poses = 0;
  std::size_t keyframes = 0, edges = 0, frames = 0;
  std::size_t placements = 0, cross_session_edges = 0;
  std::size_t pending_map_optimizations = 0;  // still to run, as in the source
  std::size_t trajectory_versions = 0;        // versions after 0, with the poses they replaced
};

// Copies every map of `from` into `to` (SQLite to PostgreSQL and back: `artslam copy-store`): maps with their
// origins; sessions with their config, dataset, state, error, expected and received counts and times; the
// inbox, GPS, IMU, ground truth; keyframes (clouds re-encoded with `to`'s codec options: the same points when
// those match), edges, every scan's pose, the front-end state; the sessions' priors, placements and
// cross-session loop edges (issue 17), a session after the sessions it was placed among; the map-level
// optimisations' log and every earlier version of the trajectories (one pending in the source pending in the copy,
// one the source ran not asked for again). Leases are not copied (no process holds a
// session of a new store). Each session is copied in steps of its own transactions and reaches its state last,
// so a copy cut short leaves it receiving (delete it and copy again). kConflict if `to` has a map of the same
// name. `progress` hears of each session as it starts.
CopyReport copy_store(const MapStore& from, MapStore& to,
                      const std::function<void(const std::string&)>& progress = {});

}  // namespace artslam::storage
