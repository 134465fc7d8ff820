#include "core/geo/local_crs.hpp"

namespace artslam {

LocalCrs::LocalCrs(const CrsTransform& transform, const Eigen::Vector3d& centre) : centre_(centre) {
  constexpr double h = 10.0;  // m: small against the Earth, large against double's rounding of 10^6 m values
  const auto f = [&](const Eigen::Vector3d& d) { return transform.from_enu(centre + d); };
  value_ = f(Eigen::Vector3d::Zero());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  std::array<Eigen::Vector3d, 3> plus, minus;
  for (int i = 0; i < 3; ++i) {
    plus[i] = f(h * I.col(i));
    minus[i] = f(-h * I.col(i));
    jacobian_.col(i) = (plus[i] - minus[i]) / (2 * h);
  }
  for (int k = 0; k < 3; ++k) hessian_[k].setZero();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d second = (plus[i] - 2 * value_ + minus[i]) / (h * h);
    for (int k = 0; k < 3; ++k) hessian_[k](i, i) = second[k];
    for (int j = i + 1; j < 3; ++j) {
      const Eigen::Vector3d ei = h * I.col(i), ej = h * I.col(j);
      const Eigen::Vector3d mixed = (f(ei + ej) - f(ei - ej) - f(-ei + ej) + f(-ei - ej)) / (4 * h * h);
      for (int k = 0; k < 3; ++k) hessian_[k](i, j) = hessian_[k](j, i) = mixed[k];
    }
  }
}

}  // namespace artslam
