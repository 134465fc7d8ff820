#include "core/registration/icp.hpp"

#include <limits>

#include "core/registration/parallel.hpp"
#include "core/registration/result.hpp"
#include "core/registration/robust_kernel.hpp"

namespace artslam {

RegistrationResult align_icp(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                             const RegistrationConfig& config) {
  if (too_small(target, source)) return failed_registration(guess);
  return run_with_threads(config.threads, [&] {
    const auto& tree = target.kdtree();
    const auto& target_points = target.points();
    const auto& normals = target.normals();
    const auto& source_points = source.points();
    const auto max_sq = static_cast<float>(config.max_correspondence_distance * config.max_correspondence_distance);

    // Each point's partner from the previous iteration seeds its next search (same answer, faster).
    std::vector<std::uint32_t> partners(source_points.size(), std::numeric_limits<std::uint32_t>::max());
    const Linearize linearize = [&](const Eigen::Isometry3d& T) {
      return deterministic_sum(source_points.size(), LinearSystem{}, [&](std::size_t i, LinearSystem& sys) {
        const Eigen::Vector3d q = T * source_points[i].cast<double>();
        std::uint32_t j;
        float sq;
        if (!tree.nearest(q.cast<float>(), max_sq, partners[i], j, sq)) {
          partners[i] = std::numeric_limits<std::uint32_t>::max();
          return;
        }
        partners[i] = j;
        const Eigen::Vector3d& n = normals[j];
        const double r = n.dot(target_points[j].cast<double>() - q);
        // r(δ) = nᵀ(t - q - ω × q - v): ∂r/∂ω = nᵀ[q]× = (n × q)ᵀ, ∂r/∂v = -nᵀ.
        Vector6d J;
        J << n.cross(q), -n;
        const double w = robust_weight(config.robust_kernel, config.robust_kernel_width, std::abs(r));
        sys.H += w * J * J.transpose();
        sys.b += w * r * J;
        sys.error += w * r * r;
        ++sys.inliers;
      });
    };
    const auto solved = gauss_newton(linearize, guess, solver_options(config));
    return finish_registration(target, source, guess, solved, config, PairErrors::kPoint, &partners);
  });
}

}  // namespace artslam
