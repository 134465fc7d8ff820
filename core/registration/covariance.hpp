#pragma once
#include <Eigen/Core>
#include <vector>

#include "core/registration/kdtree.hpp"

namespace artslam {

// Smallest eigenvalue of a regularised covariance relative to the other two (GICP paper: ε).
inline constexpr double kCovarianceEpsilon = 1e-3;

// Sample covariance of points[indices] (divided by n, as a plane fit); zero for fewer than 2 points.
Eigen::Matrix3d sample_covariance(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& indices);

// GICP's plane-to-plane regularisation (Segal et al. 2009): keep the eigenvectors, replace the
// eigenvalues by (ε, 1, 1), smallest first. The result is a unit-scale "surface" covariance whose
// smallest axis is the local normal; it stays invertible even for lines and repeated points.
Eigen::Matrix3d regularize_plane(const Eigen::Matrix3d& covariance);

// The unit normal of a (regularised or raw) covariance: its smallest eigenvector.
Eigen::Vector3d covariance_normal(const Eigen::Matrix3d& covariance);

// Per-point regularised covariances from the k nearest neighbours (the point itself included),
// computed in parallel with at most `threads` workers (0 = all).
std::vector<Eigen::Matrix3d> estimate_covariances(const std::vector<Eigen::Vector3f>& points, const KdTree& tree,
                                                  int k, int threads);

}  // namespace artslam
