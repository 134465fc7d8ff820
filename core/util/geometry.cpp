#include "core/util/geometry.hpp"

#include <cmath>

namespace artslam {

double rotation_angle(const Eigen::Matrix3d& R) {
  const Eigen::Vector3d axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2·sin(θ)·n
  return std::atan2(0.5 * axis.norm(), 0.5 * (R.trace() - 1.0));
}

bool is_finite(const Eigen::Isometry3d& pose) { return pose.matrix().allFinite(); }

}  // namespace artslam
