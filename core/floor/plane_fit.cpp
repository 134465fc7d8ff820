#include "core/floor/plane_fit.hpp"

#include <Eigen/Eigenvalues>

namespace artslam {

namespace {

Eigen::Vector3d centroid(std::span<const Eigen::Vector3f> points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p.cast<double>();
  return c / static_cast<double>(points.size());
}

Plane oriented_up(Eigen::Vector3d normal, const Eigen::Vector3d& through) {
  normal.normalize();
  if (normal.z() < 0) normal = -normal;
  return {normal, -normal.dot(through)};
}

}  // namespace

std::optional<Plane> fit_plane(std::span<const Eigen::Vector3f> points) {
  if (points.size() < 3) return std::nullopt;
  const Eigen::Vector3d c = centroid(points);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d q = p.cast<double>() - c;
    cov += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
  const Eigen::Vector3d lambda = eig.eigenvalues();
  if (!(lambda(1) > 1e-12 * lambda(2))) return std::nullopt;  // a line (or a point): no unique plane
  return oriented_up(eig.eigenvectors().col(0), c);
}

std::optional<Plane> fit_height_plane(std::span<const Eigen::Vector3f> points) {
  if (points.size() < 3) return std::nullopt;
  const Eigen::Vector3d c = centroid(points);
  // Centred normal equations for (a, b); the offset then follows from the centroid lying on the plane.
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d q = p.cast<double>() - c;
    A += q.head<2>() * q.head<2>().transpose();
    rhs += q.head<2>() * q.z();
  }
  const double det = A.determinant();
  if (!(det > 1e-12 * A.squaredNorm())) return std::nullopt;  // xy on a line: slope across it unknown
  const Eigen::Vector2d ab = A.inverse() * rhs;
  // z = a x + b y + c  <=>  -a x - b y + z - c = 0
  return oriented_up(Eigen::Vector3d(-ab.x(), -ab.y(), 1.0), c);
}

}  // namespace artslam
