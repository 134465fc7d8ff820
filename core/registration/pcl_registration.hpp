#pragma once
#include "core/registration/registration.hpp"

namespace artslam {

// PCL's registrations, kept as the reference our own solvers are measured against. Each call
// converts both clouds and lets PCL build its own trees (and, for GICP, covariances), as PCL
// always does; fitness and information are then computed by our code (score_alignment).
RegistrationResult align_pcl_gicp(const PreparedCloud& target, const PreparedCloud& source,
                                  const Eigen::Isometry3d& guess, const RegistrationConfig& config);
RegistrationResult align_pcl_icp(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& guess, const RegistrationConfig& config);
RegistrationResult align_pcl_ndt(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& guess, const RegistrationConfig& config);

}  // namespace artslam
