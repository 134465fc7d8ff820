#include "core/registration/gicp.hpp"

#include <limits>

#include "core/registration/parallel.hpp"
#include "core/registration/result.hpp"
#include "core/registration/robust_kernel.hpp"

namespace artslam {

RegistrationResult align_gicp(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                              const RegistrationConfig& config) {
  if (too_small(target, source)) return failed_registration(guess);
  return run_with_threads(config.threads, [&] {
    const auto& tree = target.kdtree();
    const auto& target_points = target.points();
    const auto& target_covs = target.covariances();
    const auto& source_points = source.points();
    const auto& source_covs = source.covariances();
    const auto max_sq = static_cast<float>(config.max_correspondence_distance * config.max_correspondence_distance);

    // Each point's partner from the previous iteration seeds its next search (same answer, faster).
    std::vector<std::uint32_t> partners(source_points.size(), std::numeric_limits<std::uint32_t>::max());
    const Linearize linearize = [&](const Eigen::Isometry3d& T) {
      const Eigen::Matrix3d R = T.linear();
      return deterministic_sum(source_points.size(), LinearSystem{}, [&](std::size_t i, LinearSystem& sys) {
        const Eigen::Vector3d q = T * source_points[i].cast<double>();
        std::uint32_t j;
        float sq;
        if (!tree.nearest(q.cast<float>(), max_sq, partners[i], j, sq)) {
          partners[i] = std::numeric_limits<std::uint32_t>::max();
          return;
        }
        partners[i] = j;
        // d = t_j - exp(δ) q ≈ d - ω × q - v, so J = [[q]×, -I].
        const Eigen::Vector3d d = target_points[j].cast<double>() - q;
        const Eigen::Matrix3d omega = (target_covs[j] + R * source_covs[i] * R.transpose()).inverse();
        Eigen::Matrix<double, 3, 6> J;
        J << skew(q), -Eigen::Matrix3d::Identity();
        const double w = robust_weight(config.robust_kernel, config.robust_kernel_width, std::sqrt(double(sq)));
        const Eigen::Matrix<double, 6, 3> JtW = w * J.transpose() * omega;
        sys.H += JtW * J;
        sys.b += JtW * d;
        sys.error += w * d.dot(omega * d);
        ++sys.inliers;
      });
    };
    const auto solved = gauss_newton(linearize, guess, solver_options(config));
    return finish_registration(target, source, guess, solved, config, PairErrors::kPlane, &partners);
  });
}

}  // namespace artslam
