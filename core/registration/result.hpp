#pragma once
#include <Eigen/Geometry>
#include <optional>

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

// How many independent error components one pair of a method's cost carries: a plane-to-plane pair (GICP,
// VGICP) constrains the motion along its normal only, a point-to-point pair (ICP) in three directions. NDT's
// score is not a sum of squares: its result is weighted by the point-to-point pairs of its fitness instead.
enum class PairErrors { kPlane = 1, kPoint = 3, kScore = 0 };

// A Gauss-Newton run as a RegistrationResult: scored with score_alignment, information from its
// last Hessian, residual_variance = cost / (pairs · errors per pair − 6); a run that was not ok becomes
// failed_registration(guess).
RegistrationResult finish_registration(const PreparedCloud& target, const PreparedCloud& source,
                                       const Eigen::Isometry3d& guess, const SolverResult& solved,
                                       const RegistrationConfig& config, PairErrors errors,
                                       const std::vector<std::uint32_t>* partners = nullptr);

// The metric information (rad⁻², m⁻²; [rotation, translation]) of a registration's result: its Hessian over
// its residual variance, what the pairs carry were their errors independent (core/graph/edge_information.hpp
// turns it into an edge's weight). Empty when the result carries none (failed, degenerate, not finite).
std::optional<Matrix6d> metric_information(const RegistrationResult& result);

// The reduced χ² of `cost` over `pairs` pairs of `per_pair` error components each, NaN when undetermined.
double reduced_chi2(double cost, std::size_t pairs, int per_pair);

}  // namespace artslam
