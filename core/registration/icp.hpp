#pragma once
#include "core/registration/registration.hpp"

namespace artslam {

// Point-to-plane ICP (Chen & Medioni 1992): nearest-neighbour pairs within
// max_correspondence_distance, residual nₜᵀ(t - T s) along the target normal (the smallest axis of
// the same covariances GICP uses), the shared Gauss-Newton loop.
RegistrationResult align_icp(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                             const RegistrationConfig& config);

}  // namespace artslam
