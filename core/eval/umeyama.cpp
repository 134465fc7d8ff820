#include "core/eval/umeyama.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <stdexcept>

namespace artslam {

Similarity3 umeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale) {
  if (src.cols() != dst.cols()) throw std::invalid_argument("umeyama: point sets differ in size");
  if (src.cols() < 2) throw std::invalid_argument("umeyama: needs at least 2 point pairs");
  const double n = static_cast<double>(src.cols());
  const Eigen::Vector3d mean_src = src.rowwise().mean();
  const Eigen::Vector3d mean_dst = dst.rowwise().mean();
  const Eigen::Matrix3Xd x = src.colwise() - mean_src;
  const Eigen::Matrix3Xd y = dst.colwise() - mean_dst;

  // Eq. 38: the cross-covariance; its SVD gives the rotation, a reflection is turned into a rotation (eq.
  // 39).
  const Eigen::Matrix3d sigma = y * x.transpose() / n;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2) = -1;

  Similarity3 T;
  T.rotation = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();  // eq. 40
  if (with_scale) {
    const double var_src = x.squaredNorm() / n;  // eq. 36
    if (var_src <= 0) throw std::invalid_argument("umeyama: source points all coincide, scale undefined");
    T.scale = svd.singularValues().dot(s) / var_src;  // eq. 42
  }
  T.translation = mean_dst - T.scale * T.rotation * mean_src;  // eq. 41
  return T;
}

}  // namespace artslam
