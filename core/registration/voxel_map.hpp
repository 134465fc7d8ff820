#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace artslam {

// One voxel's Gaussian: the mean of the points that fell in it and a covariance whose meaning
// depends on the builder (VGICP: mean of the member points' covariances; NDT: their spread).
struct GaussianVoxel {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();  // covariance⁻¹ (NDT only; VGICP adds R C Rᵀ first)
  std::size_t count = 0;
};

// Voxel Gaussians in a hash map keyed by the integer voxel coordinates floor(p / resolution).
class GaussianVoxelMap {
 public:
  using Key = Eigen::Vector3i;

  explicit GaussianVoxelMap(double resolution) : resolution_(resolution), inv_resolution_(1.0 / resolution) {}

  double resolution() const { return resolution_; }
  std::size_t size() const { return voxels_.size(); }
  const std::vector<GaussianVoxel>& voxels() const { return voxels_; }

  Key key(const Eigen::Vector3d& p) const {
    return (p * inv_resolution_).array().floor().cast<int>();
  }
  // nullptr when no voxel (with enough points) exists there.
  const GaussianVoxel* find(const Key& key) const {
    const auto it = index_.find(key);
    return it == index_.end() ? nullptr : &voxels_[it->second];
  }

  void insert(const Key& key, const GaussianVoxel& voxel) {
    index_.emplace(key, static_cast<std::uint32_t>(voxels_.size()));
    voxels_.push_back(voxel);
  }

 private:
  struct KeyHash {
    // Spatial hash of Teschner et al. (2003): large primes, xor-combined.
    std::size_t operator()(const Key& k) const {
      return static_cast<std::size_t>(static_cast<std::uint32_t>(k.x()) * 73856093u ^
                                      static_cast<std::uint32_t>(k.y()) * 19349663u ^
                                      static_cast<std::uint32_t>(k.z()) * 83492791u);
    }
  };
  struct KeyEqual {
    bool operator()(const Key& a, const Key& b) const { return a == b; }
  };

  double resolution_;
  double inv_resolution_;
  std::vector<GaussianVoxel> voxels_;
  std::unordered_map<Key, std::uint32_t, KeyHash, KeyEqual> index_;
};

// VGICP target (Koide et al. 2021): per voxel, the mean of the member points and the mean of their
// (regularised) covariances. Every voxel with at least one point is kept.
GaussianVoxelMap build_vgicp_voxels(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Eigen::Matrix3d>& covariances, double resolution);

// NDT target (Biber & Straßer 2003, Magnusson 2009): per voxel, the sample mean and covariance of
// the member points, for voxels with at least `min_points`. Small eigenvalues are raised to
// 1 % of the largest (Magnusson), so flat cells stay invertible.
GaussianVoxelMap build_ndt_voxels(const std::vector<Eigen::Vector3f>& points, double resolution,
                                  std::size_t min_points = 6);

}  // namespace artslam
