#pragma once
#include "core/types/point_cloud.hpp"

namespace artslam {

// Keeps the points whose distance from the sensor lies in [min_range, max_range], in their order,
// with their intensity and time. Non-finite points are dropped too (NaN fails every comparison).
PointCloud range_crop(const PointCloud& cloud, double min_range, double max_range);

}  // namespace artslam
