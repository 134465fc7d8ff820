#include "core/eval/map_consistency.hpp"

#include <Eigen/Eigenvalues>
#include <tbb/parallel_for.h>

#include <cmath>
#include <vector>

#include "core/registration/kdtree.hpp"

namespace artslam {

ConsistencyResult point_to_plane_consistency(const PointCloud& points, const PointCloud& surface, double max_distance,
                                             std::size_t k, std::size_t stride) {
  ConsistencyResult out;
  if (points.empty() || surface.size() < k || k < 3 || stride == 0) return out;
  const KdTree tree(surface.points);
  const std::size_t n = (points.size() + stride - 1) / stride;
  std::vector<double> distance(n, -1.0);
  const float max_sq = static_cast<float>(max_distance * max_distance);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t j) {
    const Eigen::Vector3f& p = points.points[j * stride];
    std::vector<std::uint32_t> idx;
    std::vector<float> sq;
    if (tree.knn(p, k, idx, sq) < k || sq.front() >= max_sq) return;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto i : idx) mean += surface.points[i].cast<double>();
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto i : idx) {
      const Eigen::Vector3d d = surface.points[i].cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // ascending eigenvalues
    if (!(eig.eigenvalues()[0] < 0.1 * eig.eigenvalues()[1])) return;
    distance[j] = std::abs(eig.eigenvectors().col(0).dot(p.cast<double>() - mean));
  });
  std::vector<double> kept;
  for (const double d : distance)
    if (d >= 0) kept.push_back(d);
  out.samples = kept.size();
  out.distance = error_stats(std::move(kept));
  return out;
}

}  // namespace artslam
