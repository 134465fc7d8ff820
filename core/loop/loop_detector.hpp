#pragma once
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/loop/ring_key_index.hpp"
#include "core/loop/scan_context.hpp"
#include "core/registration/registration.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// The three-phase loop detector (paper §II-G):
//   1. odometry: keyframes far back along the trajectory (min_accum_distance more than the straight line
//      between them: a detour, not the same street further back) but near in the estimate (search_radius);
//   2. Scan Context: of those, the nearest ring keys (a k-d tree over every keyframe's key, or the few
//      phase-1 keyframes directly when they are a small share), then the top_k by descriptor distance
//      under distance_threshold, each with a yaw. The query is described from its own position and from
//      lateral_shift to either side, so a revisit driven the other way, lanes aside, matches too;
//   3. registration of each survivor, the descriptor's yaw in the guess; the best fitness wins if below
//      fitness_threshold, min_overlap of the query's points are paired, and its relative heading agrees
//      with the odometry's (a relative check: opposite headings pass when odometry says opposite).
// Descriptors are made once per keyframe (the shifted query ones only when a search runs).
class LoopDetector {
 public:
  // height_offset: the sensor's height above the ground (Scan Context heights start at the ground).
  LoopDetector(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset);

  struct Stats {
    std::size_t phase1 = 0, phase2 = 0, registered = 0;  // candidates surviving each phase, last search
    bool ring_key_tree = false;                           // phase 2 ranked through the tree (else directly)
  };

  // Adds `kf` (pose = its current estimate in the map) and searches a loop between it and older keyframes.
  // Returns the accepted closure, if any (from = older keyframe).
  std::optional<LoopClosure> add(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose);
  // Keyframe poses move when the graph is optimised; phase 1 uses the latest. One pass over all keyframes.
  void update_poses(const std::function<Eigen::Isometry3d(std::uint64_t keyframe_id)>& pose_of);

  // A keyframe of an earlier session of the map (its id the graph's node id for it, core/types/prior_map.hpp),
  // at its fixed map pose: a loop candidate once map search is on, without phase 1's detour test (another
  // drive came by), never searched from and never moved by update_poses.
  void add_map_keyframe(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose, ScanContext context);
  void set_map_search(bool on) { map_search_ = on; }

  const Stats& last_stats() const { return stats_; }
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    KeyframeConstPtr keyframe;
    Eigen::Isometry3d pose;
    ScanContext context;
    mutable PreparedCloudConstPtr prepared;  // made on first use as a loop target
    bool map = false;                        // an earlier session's
  };
  const PreparedCloud& prepared(const Entry& e) const;

  LoopConfig config_;
  RegistrationConfig registration_config_;
  std::unique_ptr<Registration> registration_;
  double pairing_distance_;  // m; the overlap test's, the configured registration's own reach
  double height_offset_;
  std::vector<Entry> entries_;
  RingKeyIndex ring_keys_;  // entry i's ring key at index i
  double last_search_distance_ = -1e300;
  bool map_search_ = false;
  Stats stats_;
};

}  // namespace artslam
