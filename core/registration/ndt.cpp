#include "core/registration/ndt.hpp"

#include <array>
#include <cmath>

#include "core/registration/parallel.hpp"
#include "core/registration/result.hpp"
#include "core/registration/robust_kernel.hpp"

namespace artslam {

double ndt_gauss_d2(double resolution, double outlier_ratio) {
  // Magnusson (2009) eq. 6.8: fit -d₁ exp(-d₂ x²/2) to -log(c₁ exp(-x²/2) + c₂).
  const double c1 = 10.0 * (1.0 - outlier_ratio);
  const double c2 = outlier_ratio / (resolution * resolution * resolution);
  const double d3 = -std::log(c2);
  const double d1 = -std::log(c1 + c2) - d3;
  return -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1);
}

RegistrationResult align_ndt(const PreparedCloud& target, const PreparedCloud& source, const Eigen::Isometry3d& guess,
                             const RegistrationConfig& config) {
  if (too_small(target, source)) return failed_registration(guess);
  static const std::array<Eigen::Vector3i, 7> offsets{
      Eigen::Vector3i(0, 0, 0),  Eigen::Vector3i(1, 0, 0),  Eigen::Vector3i(-1, 0, 0), Eigen::Vector3i(0, 1, 0),
      Eigen::Vector3i(0, -1, 0), Eigen::Vector3i(0, 0, 1), Eigen::Vector3i(0, 0, -1)};
  const double d2 = ndt_gauss_d2(config.ndt_resolution);

  return run_with_threads(config.threads, [&] {
    const auto& voxels = target.ndt_voxels(config.ndt_resolution);
    const auto& source_points = source.points();

    const Linearize linearize = [&](const Eigen::Isometry3d& T) {
      return deterministic_sum(source_points.size(), LinearSystem{}, [&](std::size_t i, LinearSystem& sys) {
        const Eigen::Vector3d q = T * source_points[i].cast<double>();
        const auto key = voxels.key(q);
        bool paired = false;
        for (const auto& offset : offsets) {
          const GaussianVoxel* voxel = voxels.find(key + offset);
          if (!voxel) continue;
          const Eigen::Vector3d d = voxel->mean - q;
          const double m = d.dot(voxel->information * d);
          const double e = std::exp(-0.5 * d2 * m);
          if (e < 1e-8) continue;  // far in the tail: no gradient worth summing
          Eigen::Matrix<double, 3, 6> J;
          J << skew(q), -Eigen::Matrix3d::Identity();
          const double w = e * robust_weight(config.robust_kernel, config.robust_kernel_width, d.norm());
          const Eigen::Matrix<double, 6, 3> JtW = w * J.transpose() * voxel->information;
          const Vector6d g = JtW * d;
          sys.H += JtW * J;
          sys.b += g;
          // Newton: ∂²(-e)/∂δ² = d₂ e (JᵀΩJ - d₂ (JᵀΩd)(JᵀΩd)ᵀ); the first part is H (up to d₂).
          sys.newton_correction -= (d2 / w) * g * g.transpose();
          sys.error -= w;
          paired = true;
        }
        if (paired) ++sys.inliers;
      });
    };
    return finish_registration(target, source, guess, gauss_newton(linearize, guess, solver_options(config)), config,
                               PairErrors::kScore);
  });
}

}  // namespace artslam
