#include "core/filter/vertical_correction.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace artslam {

PointCloudPtr correct_vertical_angle(const PointCloud& cloud, double degrees) {
  auto out = std::make_shared<PointCloud>(cloud);
  const double angle = degrees * M_PI / 180.0;
  for (auto& p : out->points) {
    const Eigen::Vector3d q = p.cast<double>();
    const Eigen::Vector3d axis = q.cross(Eigen::Vector3d::UnitZ());
    if (axis.squaredNorm() < 1e-12) continue;
    p = (Eigen::AngleAxisd(angle, axis.normalized()) * q).cast<float>();
  }
  return out;
}

}  // namespace artslam
