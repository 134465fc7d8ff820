#pragma once
#include <Eigen/Geometry>

namespace artslam {

// The angle of a rotation in radians, accurate for small angles too (atan2, not acos of the trace,
// and never acos(q.w), which is half the angle).
double rotation_angle(const Eigen::Matrix3d& R);

// True if every coefficient of the pose is finite.
bool is_finite(const Eigen::Isometry3d& pose);

}  // namespace artslam
