#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

namespace artslam {

// A LiDAR cloud in the sensor frame (x forward, y left, z up, metres). Plain arrays so that the
// algorithms never depend on PCL types; PCL is used behind conversion functions only.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;  // empty, or one per point (reflectance, sensor units)
  std::vector<float> time;       // empty, or seconds relative to the scan stamp (for deskewing)

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_intensity() const { return !intensity.empty(); }
  bool has_time() const { return !time.empty(); }
  void reserve(std::size_t n, bool with_intensity = true) {
    points.reserve(n);
    if (with_intensity) intensity.reserve(n);
  }
};

using PointCloudPtr = std::shared_ptr<PointCloud>;
using PointCloudConstPtr = std::shared_ptr<const PointCloud>;

}  // namespace artslam
