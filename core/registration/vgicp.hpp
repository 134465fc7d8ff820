#pragma once
#include "core/registration/registration.hpp"

namespace artslam {

// Which target voxels a source point is paired with.
enum class VoxelNeighbourhood { kCentre, kFaces };  // 1 voxel, or it and its 6 face neighbours

// Voxelized GICP (Koide et al. 2021): the target is a map of voxel Gaussians at vgicp_resolution
// (mean of the points, mean of their covariances); a source point is paired with the voxel it falls
// in by hashing, no tree search; each pair counts as many times as the voxel has points.
RegistrationResult align_vgicp(const PreparedCloud& target, const PreparedCloud& source,
                               const Eigen::Isometry3d& guess, const RegistrationConfig& config,
                               VoxelNeighbourhood neighbourhood = VoxelNeighbourhood::kCentre);

}  // namespace artslam
