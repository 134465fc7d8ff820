#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace artslam {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// SE(3) tangent vectors are ordered [rotation ω (rad), translation v (m)] throughout registration.

// [v]×: the matrix with [v]× u = v × u.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Rodrigues: rotation by |ω| about ω/|ω|; exact for all angles, Taylor-expanded near zero.
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& omega);
// Inverse of so3_exp with |ω| in [0, π]; goes through the quaternion so that angles near π stay
// accurate (the trace formula loses the axis there).
Eigen::Vector3d so3_log(const Eigen::Matrix3d& R);

// exp of the twist [ω, v]: rotation so3_exp(ω), translation V(ω) v (the true group exponential,
// so that se3_log(se3_exp(ξ)) == ξ).
Eigen::Isometry3d se3_exp(const Vector6d& xi);
Vector6d se3_log(const Eigen::Isometry3d& T);

// Ad_T with T exp(ξ) = exp(Ad_T ξ) T, for [ω, v] ordering: [[R, 0], [[t]× R, R]].
Matrix6d se3_adjoint(const Eigen::Isometry3d& T);

}  // namespace artslam
