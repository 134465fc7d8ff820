#pragma once
#include "core/registration/registration.hpp"

namespace artslam {

// Point-to-distribution NDT (Biber & Straßer 2003; Magnusson 2009): the target is a map of voxel
// Gaussians at ndt_resolution (sample mean and covariance of its points); the score of a source
// point is -exp(-d₂/2 · dᵀΣ⁻¹d) summed over its voxel and the 6 face neighbours. Minimised by
// Gauss-Newton on the reweighted quadratic (weights exp(-d₂/2 · dᵀΣ⁻¹d)), which keeps H positive
// semi-definite; Newton's full Hessian is used instead where it is positive definite (much faster
// near the optimum). No line search: overshoots are halved by the shared solver, so ndt_step_size
// applies to PCL's NDT only.
RegistrationResult align_ndt(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                             const RegistrationConfig& config);

// Magnusson's d₂ for a uniform outlier ratio (0.55 as in PCL) and the cell edge `resolution`.
double ndt_gauss_d2(double resolution, double outlier_ratio = 0.55);

}  // namespace artslam
