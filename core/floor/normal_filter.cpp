#include "core/floor/normal_filter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>

#include "core/util/kd_tree.hpp"

namespace artslam {

std::vector<Eigen::Vector3f> keep_vertical_normals(const std::vector<Eigen::Vector3f>& points,
                                                   double max_angle_rad, int k) {
  const std::size_t n = points.size();
  if (n < 3) return {};
  const NanoflannTree tree(points);
  const std::size_t kk = std::min<std::size_t>(static_cast<std::size_t>(std::max(k, 3)), n);
  const double min_abs_z = std::cos(max_angle_rad);
  std::vector<std::uint8_t> keep(n, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
    std::vector<std::uint32_t> idx(kk);
    std::vector<float> d2(kk);
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t found = tree.knn(points[i], kk, idx.data(), d2.data());
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t j = 0; j < found; ++j) mean += points[idx[j]].cast<double>();
      mean /= static_cast<double>(found);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t j = 0; j < found; ++j) {
        const Eigen::Vector3d q = points[idx[j]].cast<double>() - mean;
        cov += q * q.transpose();
      }
      // computeDirect: closed-form 3x3, several times faster than the iterative solver.
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      const Eigen::Vector3d lambda = eig.eigenvalues();
      if (!(lambda(1) > 1e-6 * lambda(2))) continue;  // a line: the normal is undetermined
      keep[i] = std::abs(eig.eigenvectors()(2, 0)) >= min_abs_z;
    }
  });
  std::vector<Eigen::Vector3f> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(points[i]);
  return out;
}

}  // namespace artslam
