#include "core/registration/solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <optional>

namespace artslam {

namespace {

// Relative size of the smallest eigenvalue of H below which a direction is taken as unobserved
// (identical points, a single line): solving there would only amplify round-off.
constexpr double kMinConditioning = 1e-12;

bool finite(const LinearSystem& s) { return s.H.allFinite() && s.b.allFinite() && std::isfinite(s.error); }

std::optional<Vector6d> solve_step(const LinearSystem& s) {
  const Matrix6d H = 0.5 * (s.H + s.H.transpose());
  if (!is_well_conditioned(H)) return std::nullopt;
  if (!s.newton_correction.isZero(0.0)) {
    const Matrix6d N = H + 0.5 * (s.newton_correction + s.newton_correction.transpose());
    const Eigen::LLT<Matrix6d> llt(N);
    if (llt.info() == Eigen::Success && is_well_conditioned(N)) {
      const Vector6d delta = llt.solve(-s.b);
      if (delta.allFinite()) return delta;
    }
  }
  Vector6d delta = H.ldlt().solve(-s.b);
  if (!delta.allFinite()) {
    // LDLT pivots can underflow on a badly scaled H; a touch of damping makes it definite.
    delta = (H + 1e-9 * H.diagonal().maxCoeff() * Matrix6d::Identity()).llt().solve(-s.b);
    if (!delta.allFinite()) return std::nullopt;
  }
  return delta;
}

}  // namespace

bool is_well_conditioned(const Matrix6d& H) {
  if (!H.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (H + H.transpose()), Eigen::EigenvaluesOnly);
  const double max_ev = eig.eigenvalues().maxCoeff();
  return max_ev > 0.0 && eig.eigenvalues().minCoeff() >= kMinConditioning * max_ev;
}

SolverResult gauss_newton(const Linearize& linearize, const Eigen::Isometry3d& guess, const SolverOptions& options) {
  SolverResult result;
  result.transform = guess;
  // `accepted` is the last linearisation that did not make the cost worse, at `T_accepted`.
  Eigen::Isometry3d T = guess, T_accepted = guess;
  LinearSystem accepted;
  bool have_accepted = false;
  double step_scale = 1.0;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    const LinearSystem system = linearize(T);
    const bool usable = system.inliers >= options.min_inliers && finite(system);
    if (!usable && !have_accepted) return result;
    // A step that raised the cost without gaining pairs (an overshoot, or re-association cycling
    // between two sets of pairs whose optima lie in each other's basin) is taken back and retried
    // at half the length, so the run cannot oscillate until max_iterations.
    const bool worse = have_accepted && (!usable || (system.error > accepted.error && system.inliers <= accepted.inliers));
    if (worse) {
      step_scale *= 0.5;
    } else {
      accepted = system;
      T_accepted = T;
      have_accepted = true;
      step_scale = std::min(1.0, 2.0 * step_scale);  // a good step earns the length back
    }
    auto delta = solve_step(accepted);
    if (!delta) {
      if (iteration == 1) return result;
      break;
    }
    *delta *= step_scale;
    T = se3_exp(*delta) * T_accepted;
    T.linear() = so3_exp(so3_log(T.linear()));  // keep R orthonormal over many small updates
    result.iterations = iteration;
    if (delta->head<3>().norm() < options.transformation_epsilon &&
        delta->tail<3>().norm() < options.transformation_epsilon) {
      result.converged = true;
      break;
    }
  }
  result.ok = true;
  result.transform = result.converged ? T : T_accepted;
  result.hessian = accepted.H;
  result.error = accepted.error;
  result.inliers = accepted.inliers;
  return result;
}

}  // namespace artslam
