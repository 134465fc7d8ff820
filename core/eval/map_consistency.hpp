#pragma once
#include <cstddef>

#include "core/eval/error_stats.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam {

// How well two maps of one place agree (issue 17: one session's points against another's surfaces): for
// every `stride`-th point of `points` with a point of `surface` within max_distance, the distance to the plane
// of its k nearest surface points, where those are planar (smallest PCA eigenvalue under a tenth of the middle
// one: walls, ground, cars; not foliage). Both clouds in one frame. Not a registration: nothing is moved.
struct ConsistencyResult {
  std::size_t samples = 0;  // points that had a planar surface near them
  ErrorStats distance;      // m, absolute point-to-plane distances
};

ConsistencyResult point_to_plane_consistency(const PointCloud& points, const PointCloud& surface,
                                             double max_distance = 0.5, std::size_t k = 10, std::size_t stride = 1);

}  // namespace artslam
