#pragma once
#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <memory>

#include "core/types/point_cloud.hpp"

namespace artslam {

struct OctreeStats {
  std::size_t keyframes = 0;          // clouds inserted
  std::size_t rays = 0;               // rays cast (after discretisation to the leaves)
  std::size_t skipped_points = 0;     // outside the octree's cube (half_extent() around the map origin)
  std::size_t skipped_keyframes = 0;  // sensor origin outside the cube: nothing to cast from
};

// The occupancy map of the keyframes as an OctoMap octree: each keyframe cloud is cast as rays from its
// sensor origin, so the cells a ray crosses are free and the cell it ends in is occupied; cells no ray
// reached stay unknown. OctoMap stays inside the .cpp (GeographicLib-style: one translation unit).
//
// Cost: the endpoints are first discretised to the leaves (OctoMap's `discretize`: one ray per occupied
// leaf, not per point), and rays are cut at max_range (beyond it: free up to max_range, no occupied end).
// OctoMap's keys are 16 bits a leaf per axis, so the tree covers a cube of ±32768 leaves around the map
// origin (±6.5 km at 0.2 m); points outside it are skipped and counted rather than warned about per point.
class OccupancyOctree {
 public:
  OccupancyOctree(double resolution, double max_range);
  ~OccupancyOctree();
  OccupancyOctree(const OccupancyOctree&) = delete;
  OccupancyOctree& operator=(const OccupancyOctree&) = delete;

  // `cloud` in the sensor frame of a keyframe at `pose` (map frame); rays start at pose.translation().
  void insert(const PointCloud& cloud, const Eigen::Isometry3d& pose);
  // Writes the binary .bt file (maximum likelihood: free or occupied per leaf, pruned). Throws IoError.
  // Call it last: it turns the tree itself to maximum likelihood, so later inserts would start from that.
  void write_binary(const std::filesystem::path& file);

  const OctreeStats& stats() const { return stats_; }
  double resolution() const { return resolution_; }
  double half_extent() const;
  std::size_t leaves() const;  // after write_binary: of the pruned tree
  std::size_t memory_bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double resolution_, max_range_;
  OctreeStats stats_;
};

}  // namespace artslam
