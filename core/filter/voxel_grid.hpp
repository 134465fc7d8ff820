#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/types/point_cloud.hpp"
#include "core/util/voxel_hash.hpp"

namespace artslam {

// Voxel-grid downsampling on a grid of edge `resolution` anchored at the origin (core/util/voxel_hash).
//   kVoxelGrid:       one point per occupied voxel, the centroid of its points; intensity and time
//                     are averaged likewise.
//   kApproxVoxelGrid: one point per occupied voxel, the first of its points in cloud order; cheaper
//                     (no sums) and the point is a real measurement.
//   kNone:            the cloud unchanged.
// Output is sorted by voxel key (x, then y, then z), so it does not depend on the input order's
// accidents nor on how the work was split (prefilter.hpp); runs are bit-identical.
PointCloud voxel_grid(const PointCloud& cloud, double resolution,
                      DownsampleMethod method = DownsampleMethod::kVoxelGrid);

// The building blocks, for callers that split the cloud (the parallel pre-filter): the voxels of the
// points `indices` (ascending, i.e. in cloud order) of `cloud`, sorted by key; then one cloud from the
// sorted voxel lists of disjoint parts, merged in key order (in parallel, in the caller's TBB arena).
struct VoxelSample {
  VoxelKey key;
  Eigen::Vector3f point;
  float intensity = 0.f;
  float time = 0.f;
};
std::vector<VoxelSample> sample_voxels(const PointCloud& cloud, std::span<const std::uint32_t> indices,
                                       double resolution, DownsampleMethod method);
PointCloud voxels_to_cloud(std::vector<std::vector<VoxelSample>> parts, bool with_intensity, bool with_time);

}  // namespace artslam
