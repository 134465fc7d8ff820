#pragma once
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/loop/ring_key_index.hpp"
#include "core/loop/scan_context.hpp"
#include "core/registration/registration.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/prior_map.hpp"

namespace artslam {

// Where a keyframe of a new session lies in the map.
struct Placement {
  std::uint64_t query = 0;      // the session's keyframe id
  std::size_t map_keyframe = 0;  // index in the PriorMap: the keyframe the submap is rooted at
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();  // the query in that keyframe's frame
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();      // the query in the map frame
  Matrix6d information = Matrix6d::Zero();  // the registration's metric information (as LoopClosure's)
  double fitness = 0.0;                     // m²
  double overlap = 0.0;                     // share of the query's points paired
  double scan_context_distance = 1.0;       // 1 when confirmed from a prediction (no descriptor involved)
};

// Relocalisation in a stored map (issue 17), the loop detector's three phases turned to the whole map:
//   1. every map keyframe is a candidate, or with an estimate of the query's map pose (GPS in a georeferenced
//      map) those within loop.search_radius of it;
//   2. Scan Context over them: the nearest ring keys, then the descriptor distance under distance_threshold,
//      the query described from its own position and lateral_shift to either side;
//   3. each survivor's submap (the map keyframes within submap_radius of it, in its frame) registered with the
//      descriptor's yaw as the guess: the best under fitness_threshold with min_overlap of the query paired.
// One match is not a placement: a street looks like another. confirm() registers a later keyframe where the
// odometry predicts it from a candidate; the back end places the session only when it lands within
// max_disagreement of the prediction. The map is read-only here; descriptors are made once, submaps on use.
class Relocalizer {
 public:
  // contexts[i]: map keyframe i's descriptor; submaps are downsampled to submap_resolution (m).
  Relocalizer(const LoopConfig& loop, const RegistrationConfig& registration, double height_offset,
              PriorMapConstPtr map, std::vector<ScanContext> contexts, double submap_resolution);

  std::optional<Placement> search(const Keyframe& kf, const std::optional<Eigen::Isometry3d>& estimate) const;
  std::optional<Placement> confirm(const Keyframe& kf, const Eigen::Isometry3d& predicted) const;

  std::size_t searches() const { return searches_; }

 private:
  const PreparedCloud& submap(std::size_t root) const;
  // Coarse first when the guess is a descriptor's (metres off), then at the loop detector's reach.
  std::optional<Placement> register_at(const Keyframe& kf, const PreparedCloud& source, std::size_t root,
                                       const Eigen::Isometry3d& guess, bool coarse_first) const;

  LoopConfig config_;
  RegistrationConfig registration_config_;
  std::unique_ptr<Registration> registration_, coarse_;
  double pairing_distance_;
  double height_offset_;
  double submap_resolution_;
  PriorMapConstPtr map_;
  std::vector<ScanContext> contexts_;
  RingKeyIndex ring_keys_;
  mutable std::map<std::size_t, PreparedCloudConstPtr> submaps_;  // by root keyframe, bounded
  mutable std::size_t searches_ = 0;
};

// Placing a session by its keyframes in order (the back end's live search, and the map-level optimisation's for a
// session that had nothing to be placed in while it ran): every loop.min_interval metres, the standing proposal is
// confirmed where the session's own poses predict this keyframe from it, else the map is searched afresh.
class PlacementSearch {
 public:
  PlacementSearch(const Relocalizer& relocalizer, double min_interval)
      : relocalizer_(relocalizer), min_interval_(min_interval) {}
  // `accum_distance`: the keyframe's travel; `pose(id)`: the session's current estimate of its keyframe `id`;
  // `estimate`: of this keyframe in the map frame, if any (GPS). The proposal and its confirmation, once confirmed.
  std::optional<std::pair<Placement, Placement>> add(const Keyframe& kf, double accum_distance,
                                                     const std::function<Eigen::Isometry3d(std::uint64_t)>& pose,
                                                     const std::optional<Eigen::Isometry3d>& estimate);

 private:
  const Relocalizer& relocalizer_;
  double min_interval_;
  double last_ = -1e300;                // accum_distance of the last search
  std::optional<Placement> candidate_;  // proposed, waiting for the next search to confirm it
};

}  // namespace artslam
