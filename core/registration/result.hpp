#pragma once
#include <Eigen/Geometry>

#include "core/registration/registration.hpp"
#include "core/registration/solver.hpp"

namespace artslam {

struct FitnessScore {
  double fitness = std::numeric_limits<double>::infinity();  // mean squared pair distance, m²
  std::size_t correspondences = 0;
  Matrix6d point_to_point_hessian = Matrix6d::Zero();  // Σ JᵀJ of the pairs, left perturbation
};

// Nearest-neighbour pairs (source transformed by T, target KD-tree) closer than max_distance;
// the common quality measure of RegistrationResult::fitness. Runs in the calling task arena.
// `partners` (optional, one per source point) seed the searches; they do not change the answer.
FitnessScore score_alignment(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& T,
                             double max_distance, const std::vector<std::uint32_t>* partners = nullptr);

// The information matrix of a left-perturbation Hessian at T, re-expressed for the right
// perturbation T·exp(δ): exp(Ad_T δ) T = T exp(δ), so H_right = Ad_Tᵀ H_left Ad_T (symmetrised).
Matrix6d right_perturbation_information(const Matrix6d& left_hessian, const Eigen::Isometry3d& T);

// A result for an input that cannot be registered: converged=false, transform=guess, fitness=+inf.
RegistrationResult failed_registration(const Eigen::Isometry3d& guess, int iterations = 0);

// True when either cloud is too small to register (kMinRegistrationPoints).
bool too_small(const PreparedCloud& target, const PreparedCloud& source);

// Our solvers' loop settings from the config.
SolverOptions solver_options(const RegistrationConfig& config);

// A Gauss-Newton run as a RegistrationResult: scored with score_alignment, information from its
// last Hessian; a run that was not ok becomes failed_registration(guess).
RegistrationResult finish_registration(const PreparedCloud& target, const PreparedCloud& source,
                                       const Eigen::Isometry3d& guess, const SolverResult& solved,
                                       const RegistrationConfig& config,
                                       const std::vector<std::uint32_t>* partners = nullptr);

}  // namespace artslam
