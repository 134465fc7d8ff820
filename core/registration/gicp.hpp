#pragma once
#include "core/registration/registration.hpp"

namespace artslam {

// Generalized ICP (Segal et al. 2009), the paper's FAST_GICP: nearest-neighbour pairs within
// max_correspondence_distance, cost Σ dᵢᵀ (C_t + R C_s Rᵀ)⁻¹ dᵢ with plane-regularised per-point
// covariances of both clouds, Gauss-Newton on SE(3), reductions in parallel.
RegistrationResult align_gicp(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                              const RegistrationConfig& config);

}  // namespace artslam
