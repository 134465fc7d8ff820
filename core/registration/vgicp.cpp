#include "core/registration/vgicp.hpp"

#include <array>

#include "core/registration/parallel.hpp"
#include "core/registration/result.hpp"
#include "core/registration/robust_kernel.hpp"

namespace artslam {

RegistrationResult align_vgicp(const PreparedCloud& target, const PreparedCloud& source,
                               const Eigen::Isometry3d& guess, const RegistrationConfig& config,
                               VoxelNeighbourhood neighbourhood) {
  if (too_small(target, source)) return failed_registration(guess);
  static const std::array<Eigen::Vector3i, 7> offsets{
      Eigen::Vector3i(0, 0, 0),  Eigen::Vector3i(1, 0, 0),  Eigen::Vector3i(-1, 0, 0), Eigen::Vector3i(0, 1, 0),
      Eigen::Vector3i(0, -1, 0), Eigen::Vector3i(0, 0, 1), Eigen::Vector3i(0, 0, -1)};
  const std::size_t n_offsets = neighbourhood == VoxelNeighbourhood::kCentre ? 1 : offsets.size();

  return run_with_threads(config.threads, [&] {
    const auto& voxels = target.vgicp_voxels(config.vgicp_resolution);
    const auto& source_points = source.points();
    const auto& source_covs = source.covariances();

    const Linearize linearize = [&](const Eigen::Isometry3d& T) {
      const Eigen::Matrix3d R = T.linear();
      return deterministic_sum(source_points.size(), LinearSystem{}, [&](std::size_t i, LinearSystem& sys) {
        const Eigen::Vector3d q = T * source_points[i].cast<double>();
        const auto key = voxels.key(q);
        const Eigen::Matrix3d RCR = R * source_covs[i] * R.transpose();
        bool paired = false;
        for (std::size_t o = 0; o < n_offsets; ++o) {
          const GaussianVoxel* voxel = voxels.find(key + offsets[o]);
          if (!voxel) continue;
          const Eigen::Vector3d d = voxel->mean - q;
          const Eigen::Matrix3d omega = (voxel->covariance + RCR).inverse();
          Eigen::Matrix<double, 3, 6> J;
          J << skew(q), -Eigen::Matrix3d::Identity();
          const double w = static_cast<double>(voxel->count) *
                           robust_weight(config.robust_kernel, config.robust_kernel_width, d.norm());
          const Eigen::Matrix<double, 6, 3> JtW = w * J.transpose() * omega;
          sys.H += JtW * J;
          sys.b += JtW * d;
          sys.error += w * d.dot(omega * d);
          paired = true;
        }
        if (paired) ++sys.inliers;
      });
    };
    return finish_registration(target, source, guess, gauss_newton(linearize, guess, solver_options(config)), config,
                               PairErrors::kPlane);
  });
}

}  // namespace artslam
