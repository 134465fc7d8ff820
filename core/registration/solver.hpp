#pragma once
#include <Eigen/Geometry>
#include <cstddef>
#include <functional>

#include "core/registration/lie.hpp"

namespace artslam {

// The normal equations of one linearisation, summed over correspondences: H = Σ Jᵀ W J,
// b = Σ Jᵀ W r, error = Σ rᵀ W r, for residuals r(δ) ≈ r + J δ under the left perturbation
// T ← exp(δ) T, δ = [ω, v].
struct LinearSystem {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  // Newton's extra curvature term for costs that are not sums of squares (NDT's Gaussian score):
  // the step uses H + newton_correction when that is positive definite, H otherwise. Zero for the
  // least-squares methods. Information matrices always come from H.
  Matrix6d newton_correction = Matrix6d::Zero();
  double error = 0.0;
  std::size_t inliers = 0;

  LinearSystem& operator+=(const LinearSystem& o) {
    H += o.H;
    b += o.b;
    newton_correction += o.newton_correction;
    error += o.error;
    inliers += o.inliers;
    return *this;
  }
};

// Finds correspondences for T and linearises the cost there (one per method: GICP, VGICP, ICP, NDT).
using Linearize = std::function<LinearSystem(const Eigen::Isometry3d& T)>;

struct SolverOptions {
  int max_iterations = 64;
  // Stop once an update is below this in rotation norm (rad) and translation norm (m) (fast_gicp).
  double transformation_epsilon = 0.1;
  std::size_t min_inliers = 10;  // fewer correspondences: the problem is not determined
};

struct SolverResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  bool ok = false;         // false: the system was empty, non-finite or singular; transform = guess
  bool converged = false;  // ok and stopped by the epsilon test (not by max_iterations)
  int iterations = 0;
  Matrix6d hessian = Matrix6d::Zero();  // H of the last linearisation (left perturbation)
  double error = 0.0;                    // its cost Σ rᵀWr
  std::size_t inliers = 0;
};

// False for a non-finite H, or one whose smallest eigenvalue is below 1e-12 of its largest: some
// motion is not observed by the pairs (identical points, a single line), so any solution is noise.
bool is_well_conditioned(const Matrix6d& H);

// Gauss-Newton on SE(3) with re-association every iteration (ICP-style), the loop shared by all
// our methods. Each step solves H δ = -b by LDLT (Newton's H + correction when given and positive
// definite). A step that raises the cost without gaining pairs is taken back and retried at half
// length (doubling again after good steps), which ends overshoots and re-association cycles.
// A non-finite or rank-deficient first system ends the run as not ok instead of producing NaN.
SolverResult gauss_newton(const Linearize& linearize, const Eigen::Isometry3d& guess, const SolverOptions& options);

}  // namespace artslam
