#include "core/registration/lie.hpp"

#include <cmath>

namespace artslam {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

namespace {

// Coefficients of exp: R = I + a [ω]× + b [ω]×², V = I + b [ω]× + c [ω]×². Below 1e-2 rad the
// closed forms lose up to 1e-8 to cancellation, so their Taylor series are used (error < 1e-17).
struct ExpCoefficients {
  double a, b, c;
};

constexpr double kSeriesAngle = 1e-2;

ExpCoefficients exp_coefficients(double theta) {
  const double t2 = theta * theta;
  if (theta < kSeriesAngle)
    return {1.0 - t2 / 6.0 * (1.0 - t2 / 20.0), 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0),
            1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0)};
  const double s = std::sin(theta), h = std::sin(0.5 * theta);
  return {s / theta, 2.0 * h * h / t2, (theta - s) / (t2 * theta)};
}

}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& omega) {
  const auto k = exp_coefficients(omega.norm());
  const Eigen::Matrix3d W = skew(omega);
  return Eigen::Matrix3d::Identity() + k.a * W + k.b * W * W;
}

Eigen::Vector3d so3_log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the same rotation with angle in [0, π]
  const Eigen::Vector3d u = q.vec();
  const double s = u.norm();
  // angle = 2 atan2(|u|, w); angle/|u| -> 2/w as |u| -> 0 (w -> 1).
  const double scale = s < 1e-10 ? 2.0 / q.w() : 2.0 * std::atan2(s, q.w()) / s;
  return scale * u;
}

Eigen::Isometry3d se3_exp(const Vector6d& xi) {
  const Eigen::Vector3d omega = xi.head<3>();
  const auto k = exp_coefficients(omega.norm());
  const Eigen::Matrix3d W = skew(omega);
  const Eigen::Matrix3d W2 = W * W;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Matrix3d::Identity() + k.a * W + k.b * W2;
  T.translation() = (Eigen::Matrix3d::Identity() + k.b * W + k.c * W2) * xi.tail<3>();
  return T;
}

Vector6d se3_log(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d omega = so3_log(T.linear());
  const double theta = omega.norm();
  const Eigen::Matrix3d W = skew(omega);
  // V⁻¹ = I - ½[ω]× + d [ω]×², d = (1 - a / (2b)) / θ²; finite up to and including θ = π.
  double d;
  if (theta < kSeriesAngle) {
    const double t2 = theta * theta;
    d = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    const auto k = exp_coefficients(theta);
    d = (1.0 - k.a / (2.0 * k.b)) / (theta * theta);
  }
  const Eigen::Matrix3d V_inv = Eigen::Matrix3d::Identity() - 0.5 * W + d * W * W;
  Vector6d xi;
  xi << omega, V_inv * T.translation();
  return xi;
}

Matrix6d se3_adjoint(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  Matrix6d ad = Matrix6d::Zero();
  ad.topLeftCorner<3, 3>() = R;
  ad.bottomLeftCorner<3, 3>() = skew(T.translation()) * R;
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

}  // namespace artslam
