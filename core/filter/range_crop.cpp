#include "core/filter/range_crop.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

namespace artslam {

PointCloud range_crop(const PointCloud& cloud, double min_range, double max_range) {
  // Squared distances in double: no sqrt, and no float rounding at the bounds.
  const double lo = min_range * min_range, hi = max_range * max_range;
  auto in_range = [&](std::size_t i) {
    const double r2 = cloud.points[i].cast<double>().squaredNorm();
    return r2 >= lo && r2 <= hi;  // false for NaN
  };
  // Two parallel passes over fixed chunks (count, then copy to the chunk's offset): the output order
  // is the input order whatever the thread count.
  constexpr std::size_t kChunk = 8192;
  const std::size_t chunks = (cloud.size() + kChunk - 1) / kChunk;
  std::vector<std::size_t> offset(chunks + 1, 0);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    for (std::size_t i = c * kChunk; i < std::min(cloud.size(), (c + 1) * kChunk); ++i) offset[c + 1] += in_range(i);
  });
  for (std::size_t c = 0; c < chunks; ++c) offset[c + 1] += offset[c];

  PointCloud out;
  out.points.resize(offset[chunks]);
  if (cloud.has_intensity()) out.intensity.resize(offset[chunks]);
  if (cloud.has_time()) out.time.resize(offset[chunks]);
  tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
    std::size_t o = offset[c];
    for (std::size_t i = c * kChunk; i < std::min(cloud.size(), (c + 1) * kChunk); ++i) {
      if (!in_range(i)) continue;
      out.points[o] = cloud.points[i];
      if (cloud.has_intensity()) out.intensity[o] = cloud.intensity[i];
      if (cloud.has_time()) out.time[o] = cloud.time[i];
      ++o;
    }
  });
  return out;
}

}  // namespace artslam
