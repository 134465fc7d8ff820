#pragma once
#include <functional>
#include <optional>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// Region queries over a map's keyframes: the R*Tree gives the keyframes whose map-frame boxes may meet the
// box (it stores float32 bounds rounded outwards), each is then tested exactly on its double bounds.

namespace artslam::storage {

struct BoxHit {
  KeyframeSummary summary;
  std::int64_t kf = 0;  // the row key, to read its cloud
};

// The map's keyframe count and the box around their map-frame bounds, by SQL aggregates over the map's
// R*Tree rows (one per keyframe): float32 bounds rounded outwards, so it holds every keyframe's exact box.
MapExtent select_map_extent(SqlConnection& db, MapId map);

std::vector<BoxHit> select_keyframes_in_box(SqlConnection& db, MapId map, const BBox& box, std::optional<SessionId> session);

// The points of `hits` under their optimised poses that lie in `box` and pass `inside` (when given: the
// exact test of a WGS84 box), optionally voxel-downsampled. The caller holds a read transaction, so the
// hits and their clouds come from one snapshot.
RegionPoints read_points(SqlConnection& db, const std::vector<BoxHit>& hits, const BBox& box,
                         const std::function<bool(const Eigen::Vector3d&)>& inside, double voxel);

}  // namespace artslam::storage
