#include "core/geo/enu_alignment.hpp"

#include <cmath>
#include <stdexcept>

namespace artslam {

std::optional<Eigen::Isometry3d> align_yaw_translation(const std::vector<Eigen::Vector3d>& source,
                                                       const std::vector<Eigen::Vector3d>& target,
                                                       double min_spread_m) {
  if (source.size() != target.size()) throw std::invalid_argument("align_yaw_translation: sizes differ");
  if (source.size() < 2) return std::nullopt;
  Eigen::Vector3d mean_s = Eigen::Vector3d::Zero(), mean_t = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) mean_s += source[i], mean_t += target[i];
  mean_s /= static_cast<double>(source.size());
  mean_t /= static_cast<double>(source.size());
  double spread = 0.0;
  for (const auto& s : source) spread = std::max(spread, (s - mean_s).head<2>().norm());
  if (spread < 0.5 * min_spread_m) return std::nullopt;
  // 2-D Procrustes: the heading that maximises the sum of dot products of the centred horizontal pairs.
  double sin_sum = 0.0, cos_sum = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector2d a = (source[i] - mean_s).head<2>(), b = (target[i] - mean_t).head<2>();
    cos_sum += a.dot(b);
    sin_sum += a.x() * b.y() - a.y() * b.x();
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::atan2(sin_sum, cos_sum), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = mean_t - T.linear() * mean_s;
  return T;
}

}  // namespace artslam
