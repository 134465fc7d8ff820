#pragma once
#include <cstddef>

#include "core/config/slam_config.hpp"
#include "core/types/point_cloud.hpp"
#include "core/util/voxel_hash.hpp"

namespace artslam {

struct PrefilterStats {
  std::size_t points_in = 0;
  std::size_t after_crop = 0;
  std::size_t after_downsample = 0;
  std::size_t after_outlier_removal = 0;
  double crop_ms = 0, downsample_ms = 0, outlier_ms = 0, total_ms = 0;
};

// The pre-filterer (paper §II-C): range crop, voxel-grid downsampling, outlier removal.
//
// Parallel split (paper: octant pairs filtered in parallel, then merged): the cropped cloud is split
// into config.parallel_parts parts by the voxel each point falls in (part_of below), the parts are
// downsampled concurrently on config.threads threads, and their voxels are merged in voxel-key order.
// Because the grid is anchored at the origin and a part is a set of whole voxels, no voxel is split.
// The outlier test then runs in parallel over the merged cloud against one shared neighbour index,
// so points near a part boundary see their neighbours across it: the halo is the whole cloud, at no
// copying cost. The result is therefore bit-identical (same points, same order) for every thread and
// part count; only the speed changes.
PointCloudPtr prefilter(const PointCloud& raw, const PrefilterConfig& config, PrefilterStats* stats = nullptr);

// The part (0 .. parts - 1) of a voxel. Even part counts split the upper and lower half-spaces
// (z < 0 or not) into parts / 2 azimuth sectors each, odd counts make `parts` sectors; sectors
// have equal pseudo-angle and start at the -x axis. parts = 8 gives the octants, parts = 4 the
// paper's four pairs of octants (each a quadrant of the upper or lower half), parts = 2 the halves.
int part_of(const VoxelKey& voxel, int parts);

}  // namespace artslam
