#pragma once
#include <cstdint>
#include <vector>

#include "core/types/point_cloud.hpp"

namespace artslam {

// Outlier tests, one flag per point (1 = keep). Each point's verdict depends on the whole cloud only,
// never on how the work is split, so the tests run in parallel (in the caller's TBB arena) and give
// the same flags whatever the thread count.

// PCL's RadiusOutlierRemoval semantics: kept if at least `min_neighbors` OTHER points lie within
// `radius` (distance <= radius). Neighbours are counted in a hash grid of cells of edge `radius`, so
// only the 27 cells around a point are looked at, and counting stops at min_neighbors.
std::vector<std::uint8_t> radius_inliers(const PointCloud& cloud, double radius, int min_neighbors);

// PCL's StatisticalOutlierRemoval semantics: d_i = mean distance from point i to its `mean_k` nearest
// other points; kept if d_i <= mean(d) + stddev_mul · stddev(d) (sample standard deviation over the
// cloud). Clouds of fewer than two points are kept whole.
std::vector<std::uint8_t> statistical_inliers(const PointCloud& cloud, int mean_k, double stddev_mul);

// The flagged points, in cloud order, with their intensity and time.
PointCloud select(const PointCloud& cloud, const std::vector<std::uint8_t>& keep);

inline PointCloud radius_outlier_removal(const PointCloud& cloud, double radius, int min_neighbors) {
  return select(cloud, radius_inliers(cloud, radius, min_neighbors));
}
inline PointCloud statistical_outlier_removal(const PointCloud& cloud, int mean_k, double stddev_mul) {
  return select(cloud, statistical_inliers(cloud, mean_k, stddev_mul));
}

}  // namespace artslam
