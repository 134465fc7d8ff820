#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace artslam {

// A map's points in double precision: map-frame (ENU) coordinates before any rounding to float, or
// absolute coordinates of a georeferenced CRS (UTM northings and ECEF are ~10^6–10^7 m, where float32
// keeps only decimetres).
struct MapCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<float> intensity;  // empty, or one per point

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
};

}  // namespace artslam
