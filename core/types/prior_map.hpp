#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/types/point_cloud.hpp"

namespace artslam {

// A keyframe of one of a map's earlier sessions, where the map has it.
struct MapKeyframe {
  std::int64_t session = 0;       // the session it belongs to (the store's id; any tag offline)
  std::uint64_t keyframe_id = 0;  // its index in that session
  double stamp = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // map frame
  PointCloudConstPtr cloud;                                 // filtered cloud, sensor frame
};

// What a new session of a map is placed in and closes loops with (issue 17): the keyframes of the map's earlier
// sessions. `georeferenced`: the map frame is ENU at the map's origin (some session had GPS), so a session with
// GPS is in the map frame already, up to the GPS error.
struct PriorMap {
  std::vector<MapKeyframe> keyframes;
  bool georeferenced = false;
};
using PriorMapConstPtr = std::shared_ptr<const PriorMap>;

// In the back end's graph, map keyframe i is node kMapNodeBase + i; the session's own keyframes keep their ids.
inline constexpr std::uint64_t kMapNodeBase = std::uint64_t{1} << 62;
inline bool is_map_node(std::uint64_t node) { return node >= kMapNodeBase; }
inline std::size_t map_index(std::uint64_t node) { return static_cast<std::size_t>(node - kMapNodeBase); }

}  // namespace artslam
