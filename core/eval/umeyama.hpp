#pragma once
#include <Eigen/Core>

namespace artslam {

// x ↦ s·R·x + t. With s = 1 it is a rigid motion.
struct Similarity3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return scale * (rotation * x) + translation; }
};

// The R, t (and s if with_scale) minimising Σ‖dst_i − (s·R·src_i + t)‖², in closed form
// (Umeyama 1991, "Least-squares estimation of transformation parameters between two point patterns",
// eqs. 38–42). src and dst are 3×N with N ≥ 2, column i of one matching column i of the other.
// Throws std::invalid_argument on fewer than 2 points or, with scale, on all-equal src points.
Similarity3 umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale);

}  // namespace artslam
