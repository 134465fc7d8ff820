#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "core/types/map_cloud.hpp"
#include "core/types/point_cloud.hpp"
#include "core/util/voxel_hash.hpp"

namespace artslam {

// The merged map of many clouds, built one cloud at a time: each voxel keeps the running sum of the points
// that fell in it, so memory grows with the occupied voxels only, never with the number of clouds, and no
// flattened index can overflow on large extents (PCL's VoxelGrid does). The map is the voxels' centroids.
class VoxelMap {
 public:
  explicit VoxelMap(double resolution);

  // Adds `cloud`, given in a sensor frame at `pose` (map frame).
  void add(const PointCloud& cloud, const Eigen::Isometry3d& pose);
  // Centroids with mean intensity, in order of first occupation.
  PointCloudPtr cloud() const;
  // The same in double precision, for georeferenced exports (core/map/georeferenced_export.hpp).
  MapCloud centroids() const;
  std::size_t size() const { return sums_.size(); }
  double resolution() const { return resolution_; }

 private:
  struct Sum {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
    double intensity = 0.0;
    std::uint32_t count = 0;
  };
  double resolution_, inv_resolution_;
  VoxelIndex index_;
  std::vector<Sum> sums_;
};

}  // namespace artslam
