#include "core/graph/edge_information.hpp"

#include <Eigen/Eigenvalues>

namespace artslam {

Matrix6d edge_information(const Matrix6d& metric, const EdgeNoise& noise) {
  // Invert through the eigen decomposition: a direction registration barely observed (a corridor's axis)
  // has a huge covariance there, which must stay huge, not become a numerical accident.
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (metric + metric.transpose()));
  const Eigen::Matrix<double, 6, 1> values = eig.eigenvalues().cwiseMax(1e-12);
  Matrix6d covariance = noise.scale * eig.eigenvectors() * values.cwiseInverse().asDiagonal() *
                        eig.eigenvectors().transpose();
  covariance.diagonal().head<3>().array() += noise.min_stddev_rotation * noise.min_stddev_rotation;
  covariance.diagonal().tail<3>().array() += noise.min_stddev_translation * noise.min_stddev_translation;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> inv(0.5 * (covariance + covariance.transpose()));
  return inv.eigenvectors() * inv.eigenvalues().cwiseMax(1e-30).cwiseInverse().asDiagonal() *
         inv.eigenvectors().transpose();
}

Matrix6d diagonal_information(double rotation_stddev, double translation_stddev) {
  Matrix6d info = Matrix6d::Zero();
  info.diagonal().head<3>().setConstant(1.0 / (rotation_stddev * rotation_stddev));
  info.diagonal().tail<3>().setConstant(1.0 / (translation_stddev * translation_stddev));
  return info;
}

EdgeNoise odometry_noise(const GraphConfig& g) {
  return {g.odometry_noise_scale, g.odometry_min_stddev_rotation, g.odometry_min_stddev_translation};
}

EdgeNoise loop_noise(const GraphConfig& g) {
  return {g.loop_noise_scale, g.loop_min_stddev_rotation, g.loop_min_stddev_translation};
}

}  // namespace artslam
