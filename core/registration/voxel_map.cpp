#include "core/registration/voxel_map.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace artslam {

namespace {

// Point indices grouped by voxel: sort by key once instead of growing per-voxel vectors.
struct VoxelGroups {
  std::vector<std::uint32_t> order;                         // point indices, grouped
  std::vector<std::pair<std::size_t, std::size_t>> ranges;  // [begin, end) into order, per voxel
  std::vector<GaussianVoxelMap::Key> keys;
};

VoxelGroups group_by_voxel(const GaussianVoxelMap& map, const std::vector<Eigen::Vector3f>& points) {
  std::vector<GaussianVoxelMap::Key> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) keys[i] = map.key(points[i].cast<double>());
  const auto less = [](const GaussianVoxelMap::Key& a, const GaussianVoxelMap::Key& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  VoxelGroups groups;
  groups.order.resize(points.size());
  std::iota(groups.order.begin(), groups.order.end(), 0u);
  std::sort(groups.order.begin(), groups.order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return less(keys[a], keys[b]); });
  for (std::size_t begin = 0; begin < groups.order.size();) {
    std::size_t end = begin + 1;
    while (end < groups.order.size() && keys[groups.order[end]] == keys[groups.order[begin]]) ++end;
    groups.ranges.emplace_back(begin, end);
    groups.keys.push_back(keys[groups.order[begin]]);
    begin = end;
  }
  return groups;
}

}  // namespace

GaussianVoxelMap build_vgicp_voxels(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Eigen::Matrix3d>& covariances, double resolution) {
  GaussianVoxelMap map(resolution);
  const auto groups = group_by_voxel(map, points);
  for (std::size_t v = 0; v < groups.ranges.size(); ++v) {
    const auto [begin, end] = groups.ranges[v];
    GaussianVoxel voxel;
    for (std::size_t j = begin; j < end; ++j) {
      voxel.mean += points[groups.order[j]].cast<double>();
      voxel.covariance += covariances[groups.order[j]];
    }
    voxel.count = end - begin;
    voxel.mean /= static_cast<double>(voxel.count);
    voxel.covariance /= static_cast<double>(voxel.count);
    map.insert(groups.keys[v], voxel);
  }
  return map;
}

GaussianVoxelMap build_ndt_voxels(const std::vector<Eigen::Vector3f>& points, double resolution,
                                  std::size_t min_points) {
  GaussianVoxelMap map(resolution);
  const auto groups = group_by_voxel(map, points);
  for (std::size_t v = 0; v < groups.ranges.size(); ++v) {
    const auto [begin, end] = groups.ranges[v];
    if (end - begin < std::max<std::size_t>(min_points, 3)) continue;
    GaussianVoxel voxel;
    voxel.count = end - begin;
    for (std::size_t j = begin; j < end; ++j) voxel.mean += points[groups.order[j]].cast<double>();
    voxel.mean /= static_cast<double>(voxel.count);
    for (std::size_t j = begin; j < end; ++j) {
      const Eigen::Vector3d d = points[groups.order[j]].cast<double>() - voxel.mean;
      voxel.covariance += d * d.transpose();
    }
    voxel.covariance /= static_cast<double>(voxel.count - 1);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(voxel.covariance);
    const double floor_value = std::max(0.01 * eig.eigenvalues().maxCoeff(), 1e-6);
    if (!std::isfinite(floor_value)) continue;
    const Eigen::Vector3d values = eig.eigenvalues().cwiseMax(floor_value);
    const Eigen::Matrix3d& V = eig.eigenvectors();
    voxel.covariance = V * values.asDiagonal() * V.transpose();
    voxel.information = V * values.cwiseInverse().asDiagonal() * V.transpose();
    map.insert(groups.keys[v], voxel);
  }
  return map;
}

}  // namespace artslam
