#include "core/filter/range_crop.hpp"

namespace artslam {

PointCloud range_crop(const PointCloud& cloud, double min_range, double max_range) {
  // Squared distances in double: no sqrt, and no float rounding at the bounds.
  const double lo = min_range * min_range, hi = max_range * max_range;
  PointCloud out;
  out.reserve(cloud.size(), cloud.has_intensity());
  if (cloud.has_time()) out.time.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double r2 = cloud.points[i].cast<double>().squaredNorm();
    if (!(r2 >= lo && r2 <= hi)) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.has_intensity()) out.intensity.push_back(cloud.intensity[i]);
    if (cloud.has_time()) out.time.push_back(cloud.time[i]);
  }
  return out;
}

}  // namespace artslam
