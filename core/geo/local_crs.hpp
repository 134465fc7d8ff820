#pragma once
#include <Eigen/Core>
#include <array>

#include "core/geo/crs.hpp"

namespace artslam {

// A CRS transform near one point (a keyframe's cloud), as its second-order Taylor expansion around it:
// from_enu(p) ≈ f(c) + J d + ½ dᵀ H d, d = p − c, J and H by central differences of the exact transform with a
// 10 m step. UTM through geodetic coordinates costs ~1 µs a point; this costs a few multiplications, and the next
// term of the expansion is ~ |d|³ / R² (R the Earth's radius): 2.5e-8 m at 100 m, far below LAS's 1 mm. Exact
// for ENU and ECEF (affine). Meant for points within a few hundred metres of the centre.
class LocalCrs {
 public:
  LocalCrs(const CrsTransform& transform, const Eigen::Vector3d& centre);
  Eigen::Vector3d from_enu(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - centre_;
    Eigen::Vector3d out = value_ + jacobian_ * d;
    for (int k = 0; k < 3; ++k) out[k] += 0.5 * d.dot(hessian_[k] * d);
    return out;
  }

 private:
  Eigen::Vector3d centre_, value_;
  Eigen::Matrix3d jacobian_;
  std::array<Eigen::Matrix3d, 3> hessian_;
};

}  // namespace artslam
