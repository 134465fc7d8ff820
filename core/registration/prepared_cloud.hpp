#pragma once
#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/registration/kdtree.hpp"
#include "core/registration/voxel_map.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam {

// A cloud made ready for registration once and then reused: keyframes are registration targets
// many times, and each scan is a source once and the next scan's target after. Everything derived
// (KD-tree, per-point covariances, normals, voxel Gaussians) is computed on first use, once, from
// any number of threads, and kept with the cloud. Immutable from the outside, hence shareable.
class PreparedCloud;
using PreparedCloudConstPtr = std::shared_ptr<const PreparedCloud>;

class PreparedCloud {
 public:
  // A null cloud is treated as empty. `config` gives num_neighbors (covariances) and threads.
  PreparedCloud(PointCloudConstPtr cloud, const RegistrationConfig& config);
  ~PreparedCloud();
  PreparedCloud(const PreparedCloud&) = delete;
  PreparedCloud& operator=(const PreparedCloud&) = delete;

  const PointCloudConstPtr& cloud() const { return cloud_; }
  const std::vector<Eigen::Vector3f>& points() const { return cloud_->points; }
  std::size_t size() const { return cloud_->points.size(); }

  const KdTree& kdtree() const;
  // GICP's plane-regularised covariances from num_neighbors neighbours, one per point.
  const std::vector<Eigen::Matrix3d>& covariances() const;
  // Unit surface normals (smallest covariance axis), one per point; for point-to-plane ICP.
  const std::vector<Eigen::Vector3d>& normals() const;
  // Voxel Gaussians for VGICP and NDT; one map kept per resolution asked for.
  const GaussianVoxelMap& vgicp_voxels(double resolution) const;
  const GaussianVoxelMap& ndt_voxels(double resolution) const;

 private:
  friend PreparedCloudConstPtr prepare_moved(const PreparedCloud&, PointCloudConstPtr,
                                             const std::vector<Eigen::Matrix3d>&, const RegistrationConfig&);
  struct VoxelMapEntry {
    bool ndt;
    double resolution;
    std::unique_ptr<const GaussianVoxelMap> map;
  };
  const GaussianVoxelMap& voxels(bool ndt, double resolution) const;

  PointCloudConstPtr cloud_;
  int num_neighbors_;
  int threads_;

  mutable std::once_flag kdtree_once_, covariances_once_, normals_once_;
  mutable std::unique_ptr<const KdTree> kdtree_;
  mutable std::vector<Eigen::Matrix3d> covariances_;
  mutable std::vector<Eigen::Vector3d> normals_;
  mutable std::mutex voxels_mutex_;
  mutable std::vector<VoxelMapEntry> voxel_maps_;
};

// Wraps `cloud` and computes now what config.method needs in either role (target or source), so
// that the cost is paid here rather than inside the first align(). Our methods' fitness needs the
// KD-tree of the target, so every method builds one.
PreparedCloudConstPtr prepare_cloud(PointCloudConstPtr cloud, const RegistrationConfig& config);

// `before`'s cloud after each point i moved rigidly with rotation rotations[i] (a deskew: neighbours move together,
// so a neighbourhood keeps its shape): its covariances turned by rotations[i] instead of estimated again (the
// costly part, done once on the parallel pre-filter workers), the KD-tree built for the moved points. Same
// points in the same order as `before`.
PreparedCloudConstPtr prepare_moved(const PreparedCloud& before, PointCloudConstPtr moved,
                                    const std::vector<Eigen::Matrix3d>& rotations, const RegistrationConfig& config);

}  // namespace artslam
