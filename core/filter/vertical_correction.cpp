#include "core/filter/vertical_correction.hpp"

#include <cmath>

namespace artslam {

PointCloudPtr correct_vertical_angle(const PointCloud& cloud, double degrees) {
  auto out = std::make_shared<PointCloud>(cloud);
  const double angle = degrees * M_PI / 180.0;
  const double c = std::cos(angle), s = std::sin(angle);
  // Rodrigues about a = (q × z) / r, r = |q × z|, a ⟂ q: q' = q cos + (a × q) sin, and
  // (q × z) × q = |q|² z − q_z q. No trigonometry per point (this runs on every raw point).
  for (auto& p : out->points) {
    const double x = p.x(), y = p.y(), z = p.z();
    const double r2 = x * x + y * y;
    if (r2 < 1e-12) continue;
    const double k = s / std::sqrt(r2);
    p = Eigen::Vector3f(static_cast<float>(x * c - z * x * k), static_cast<float>(y * c - z * y * k),
                        static_cast<float>(z * c + r2 * k));
  }
  return out;
}

}  // namespace artslam
