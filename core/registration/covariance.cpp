#include "core/registration/covariance.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>

#include "core/registration/parallel.hpp"

namespace artslam {

Eigen::Matrix3d sample_covariance(const std::vector<Eigen::Vector3f>& points,
                                  const std::vector<std::uint32_t>& indices) {
  if (indices.size() < 2) return Eigen::Matrix3d::Zero();
  // Centre on the first point before summing: coordinates far from the origin (hundreds of
  // metres) would otherwise cancel in Σxxᵀ - n μμᵀ. Six sums, the matrix being symmetric.
  const Eigen::Vector3d origin = points[indices.front()].cast<double>();
  double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  for (const auto i : indices) {
    const double x = points[i].x() - origin.x(), y = points[i].y() - origin.y(), z = points[i].z() - origin.z();
    sx += x, sy += y, sz += z;
    sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
  }
  const double inv_n = 1.0 / static_cast<double>(indices.size());
  const double mx = sx * inv_n, my = sy * inv_n, mz = sz * inv_n;
  Eigen::Matrix3d c;
  c(0, 0) = sxx * inv_n - mx * mx;
  c(1, 1) = syy * inv_n - my * my;
  c(2, 2) = szz * inv_n - mz * mz;
  c(0, 1) = c(1, 0) = sxy * inv_n - mx * my;
  c(0, 2) = c(2, 0) = sxz * inv_n - mx * mz;
  c(1, 2) = c(2, 1) = syz * inv_n - my * mz;
  return c;
}

Eigen::Vector3d covariance_normal(const Eigen::Matrix3d& covariance) {
  // Closed-form 3x3 solver: several times faster than the iterative one, and the smallest axis
  // of a surface patch is well separated from the other two.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(covariance);
  const Eigen::Vector3d n = eig.eigenvectors().col(0);
  return n.allFinite() && n.squaredNorm() > 0.5 ? n.normalized() : Eigen::Vector3d::UnitZ();
}

Eigen::Matrix3d regularize_plane(const Eigen::Matrix3d& covariance) {
  // V diag(ε, 1, 1) Vᵀ = I - (1 - ε) n nᵀ: only the normal matters.
  const Eigen::Vector3d n = covariance_normal(covariance);
  return Eigen::Matrix3d::Identity() - (1.0 - kCovarianceEpsilon) * n * n.transpose();
}

std::vector<Eigen::Matrix3d> estimate_covariances(const std::vector<Eigen::Vector3f>& points, const KdTree& tree,
                                                  int k, int threads) {
  std::vector<Eigen::Matrix3d> covariances(points.size());
  const auto count = static_cast<std::size_t>(std::max(k, 1));
  // Visit the points in the tree's spatial order: consecutive queries touch the same leaves.
  const auto& order = tree.spatial_order();
  run_with_threads(threads, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 64), [&](const auto& range) {
      std::vector<std::uint32_t> indices;
      std::vector<float> sq_dists;
      for (std::size_t o = range.begin(); o != range.end(); ++o) {
        const std::uint32_t i = order[o];
        tree.knn(points[i], count, indices, sq_dists);
        covariances[i] = regularize_plane(sample_covariance(points, indices));
      }
    });
  });
  return covariances;
}

}  // namespace artslam
