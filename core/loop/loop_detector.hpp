#pragma once
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/loop/scan_context.hpp"
#include "core/registration/registration.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// The three-phase loop detector (paper §II-G):
//   1. odometry: keyframes far back along the trajectory (min_accum_distance) but near in the current
//      estimate (search_radius);
//   2. Scan Context: of those, the top_k most similar descriptors under distance_threshold, each with a yaw;
//   3. registration of each survivor, the yaw in the guess; the best fitness wins if below fitness_threshold.
class LoopDetector {
 public:
  // height_offset: the sensor's height above the ground (Scan Context heights start at the ground).
  LoopDetector(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset);

  struct Stats {
    std::size_t phase1 = 0, phase2 = 0, registered = 0;  // candidates surviving each phase, last search
  };

  // Adds `kf` (pose = its current estimate in the map) and searches a loop between it and older keyframes.
  // Returns the accepted closure, if any (from = older keyframe).
  std::optional<LoopClosure> add(const KeyframeConstPtr& kf, const Eigen::Isometry3d& pose);
  // Keyframe poses move when the graph is optimised; phase 1 uses the latest. One pass over all keyframes.
  void update_poses(const std::function<Eigen::Isometry3d(std::uint64_t keyframe_id)>& pose_of);

  const Stats& last_stats() const { return stats_; }
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    KeyframeConstPtr keyframe;
    Eigen::Isometry3d pose;
    ScanContext context;
    mutable PreparedCloudConstPtr prepared;  // made on first use as a loop target
  };
  const PreparedCloud& prepared(const Entry& e) const;

  LoopConfig config_;
  RegistrationConfig registration_config_;
  std::unique_ptr<Registration> registration_;
  double height_offset_;
  std::vector<Entry> entries_;
  double last_search_distance_ = -1e300;
  Stats stats_;
};

}  // namespace artslam
