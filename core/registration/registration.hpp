#pragma once
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <memory>

#include "core/config/slam_config.hpp"
#include "core/registration/lie.hpp"
#include "core/registration/prepared_cloud.hpp"

// Scan matching behind one interface (paper §II-D): ICP, GICP, VGICP, NDT, ours and PCL's.

namespace artslam {

struct RegistrationResult {
  // T_target_source: maps source points into the target frame. Equal to the guess when the problem
  // was degenerate (too few points or pairs, an unobserved motion); after max_iterations without
  // meeting the epsilon test it is the last accepted estimate, with converged = false.
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  // Mean squared distance (m²) from each transformed source point to its nearest target point, over
  // the pairs closer than max_correspondence_distance. Computed the same way for every method, so
  // that numbers compare. +inf when there is no such pair or the registration failed.
  double fitness = std::numeric_limits<double>::infinity();
  bool converged = false;  // stopped by the epsilon test (ours) / hasConverged() (PCL), not degenerate
  int iterations = 0;
  // Gauss-Newton Hessian JᵀWJ of the method's own cost at the result, for the perturbation
  // T·exp(δ), δ = [rotation (rad), translation (m)] in the source frame: usable as the information
  // matrix of an edge T_target_source, up to a scale (GICP's unit-scale covariances make it
  // relative, not metric). PCL methods: the point-to-point Hessian Σ JᵀJ over the fitness pairs.
  // Symmetric positive semi-definite; zero when the registration failed.
  Matrix6d information = Matrix6d::Zero();
  // The cost per degree of freedom at the result (the reduced χ², in the cost's units): the scale that makes
  // information / residual_variance metric (rad⁻², m⁻²) were the pairs' errors independent. NaN when failed.
  double residual_variance = std::numeric_limits<double>::quiet_NaN();
  std::size_t correspondences = 0;  // pairs behind `fitness`
};

class Registration {
 public:
  virtual ~Registration() = default;
  // Aligns source onto target starting from guess (T_target_source). Const and thread-safe: one
  // instance may serve many threads (each call runs in its own task arena).
  virtual RegistrationResult align(const PreparedCloud& target, const PreparedCloud& source,
                                   const Eigen::Isometry3d& guess) const = 0;
};

// The matcher selected by config.method, with the rest of config as its parameters.
std::unique_ptr<Registration> make_registration(const RegistrationConfig& config);

// Fewer points than this in either cloud: align() returns a failed result without trying.
inline constexpr std::size_t kMinRegistrationPoints = 10;

}  // namespace artslam
