#pragma once
#include <Eigen/Geometry>
#include <array>
#include <cstddef>

#include "core/registration/prepared_cloud.hpp"

namespace artslam {

// Where the source's surfaces land against the target's under a transform, axis by axis: for the
// source points whose nearest target point (within max_distance) lies on a surface facing a target
// axis (normal within max_normal_angle of it), the median signed point-to-plane distance, positive
// along the axis. A wall ahead of the sensor placed 0.2 m too far forward reads +0.2 on x. Unlike a
// registration it takes no step; it reads how far a given pose (e.g. a ground truth) is from the
// geometry, direction by direction. Runs on the calling thread.
struct AxisOffset {
  double median_m = 0.0;  // 0 when there is no such pair
  std::size_t pairs = 0;
};
std::array<AxisOffset, 3> surface_offsets(const PreparedCloud& target, const PreparedCloud& source,
                                          const Eigen::Isometry3d& T_target_source, double max_distance,
                                          double max_normal_angle_rad = 0.3);

}  // namespace artslam
