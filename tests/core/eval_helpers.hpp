#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "core/io/trajectory_io.hpp"

namespace artslam::test {

inline Eigen::Isometry3d pose_xyz_yaw(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() << x, y, z;
  return p;
}

inline double deg(double d) {
  return d * std::numbers::pi / 180.0;
}

// n poses along +x, `step` metres apart, heading +x.
inline Trajectory straight_line(std::size_t n, double step = 1.0) {
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) t.poses.push_back(pose_xyz_yaw(step * static_cast<double>(i), 0, 0));
  return t;
}

// A curvy 3D path with changing orientation, for alignment tests.
inline Trajectory wiggly_path(std::size_t n) {
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = static_cast<double>(i);
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = (Eigen::AngleAxisd(0.03 * s, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(0.1 * std::sin(0.2 * s), Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
    p.translation() << 10 * std::cos(0.03 * s) + 0.5 * s, 10 * std::sin(0.03 * s), 0.3 * std::sin(0.1 * s);
    t.poses.push_back(p);
  }
  return t;
}

}  // namespace artslam::test
