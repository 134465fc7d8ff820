#include "core/registration/result.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "core/registration/parallel.hpp"

namespace artslam {

FitnessScore score_alignment(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& T,
                             double max_distance, const std::vector<std::uint32_t>* partners) {
  FitnessScore score;
  if (target.size() == 0 || source.size() == 0) return score;
  struct Acc {
    double sum = 0.0;
    std::size_t n = 0;
    Matrix6d H = Matrix6d::Zero();
    Acc& operator+=(const Acc& o) {
      sum += o.sum;
      n += o.n;
      H += o.H;
      return *this;
    }
  };
  const auto& tree = target.kdtree();
  const auto max_sq = static_cast<float>(max_distance * max_distance);
  const Eigen::Isometry3f Tf = T.cast<float>();
  const Acc acc = deterministic_sum(source.size(), Acc{}, [&](std::size_t i, Acc& a) {
    std::uint32_t j;
    float sq;
    const auto candidate = partners ? (*partners)[i] : std::numeric_limits<std::uint32_t>::max();
    if (!tree.nearest(Tf * source.points()[i], max_sq, candidate, j, sq)) return;
    a.sum += sq;
    ++a.n;
    // Residual q - t_j with q = exp(δ) T p: ∂/∂δ = [-[q]×, I].
    Eigen::Matrix<double, 3, 6> J;
    J << -skew(T * source.points()[i].cast<double>()), Eigen::Matrix3d::Identity();
    a.H += J.transpose() * J;
  });
  score.correspondences = acc.n;
  if (acc.n > 0) score.fitness = acc.sum / static_cast<double>(acc.n);
  score.point_to_point_hessian = acc.H;
  return score;
}

Matrix6d right_perturbation_information(const Matrix6d& left_hessian, const Eigen::Isometry3d& T) {
  const Matrix6d ad = se3_adjoint(T);
  const Matrix6d H = ad.transpose() * left_hessian * ad;
  return 0.5 * (H + H.transpose());
}

std::optional<Matrix6d> metric_information(const RegistrationResult& result) {
  const double variance = result.residual_variance;
  if (!result.converged || !(variance > 0) || !std::isfinite(variance) || !result.information.allFinite())
    return std::nullopt;
  const Matrix6d info = 0.5 * (result.information + result.information.transpose()) / variance;
  if (info.ldlt().info() != Eigen::Success || !(info.diagonal().minCoeff() > 0)) return std::nullopt;
  return info;
}

double reduced_chi2(double cost, std::size_t pairs, int per_pair) {
  const double dof = static_cast<double>(pairs) * per_pair - 6.0;
  if (!(dof > 0) || !std::isfinite(cost)) return std::numeric_limits<double>::quiet_NaN();
  return cost / dof;
}

RegistrationResult failed_registration(const Eigen::Isometry3d& guess, int iterations) {
  RegistrationResult result;
  result.transform = guess;
  result.iterations = iterations;
  return result;
}

bool too_small(const PreparedCloud& target, const PreparedCloud& source) {
  return target.size() < kMinRegistrationPoints || source.size() < kMinRegistrationPoints;
}

SolverOptions solver_options(const RegistrationConfig& config) {
  SolverOptions options;
  options.max_iterations = config.max_iterations;
  options.transformation_epsilon = config.transformation_epsilon;
  return options;
}

RegistrationResult finish_registration(const PreparedCloud& target, const PreparedCloud& source,
                                       const Eigen::Isometry3d& guess, const SolverResult& solved,
                                       const RegistrationConfig& config, PairErrors errors,
                                       const std::vector<std::uint32_t>* partners) {
  if (!solved.ok) return failed_registration(guess, solved.iterations);
  const auto score = score_alignment(target, source, solved.transform, config.max_correspondence_distance, partners);
  RegistrationResult result;
  result.transform = solved.transform;
  result.converged = solved.converged && score.correspondences > 0;
  result.iterations = solved.iterations;
  result.fitness = score.fitness;
  result.correspondences = score.correspondences;
  if (errors == PairErrors::kScore) {
    result.information = right_perturbation_information(score.point_to_point_hessian, solved.transform);
    result.residual_variance = reduced_chi2(score.fitness * static_cast<double>(score.correspondences),
                                            score.correspondences, 3);
  } else {
    result.information = right_perturbation_information(solved.hessian, solved.transform);
    result.residual_variance = reduced_chi2(solved.error, solved.inliers, static_cast<int>(errors));
  }
  return result;
}

}  // namespace artslam
