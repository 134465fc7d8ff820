#include "core/registration/surface_offsets.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace artslam {

std::array<AxisOffset, 3> surface_offsets(const PreparedCloud& target, const PreparedCloud& source,
                                          const Eigen::Isometry3d& T_target_source, double max_distance,
                                          double max_normal_angle_rad) {
  std::array<AxisOffset, 3> out{};
  if (target.size() == 0 || source.size() == 0) return out;
  const auto& normals = target.normals();
  const auto& tree = target.kdtree();
  const double min_cos = std::cos(max_normal_angle_rad);
  const auto max_sq = static_cast<float>(max_distance * max_distance);
  std::array<std::vector<double>, 3> offsets;
  for (const auto& p : source.points()) {
    const Eigen::Vector3d q = T_target_source * p.cast<double>();
    std::uint32_t j;
    float sq;
    if (!tree.nearest(q.cast<float>(), max_sq, j, sq)) continue;
    const Eigen::Vector3d& n = normals[j];
    const double d = n.dot(q - target.points()[j].cast<double>());
    for (int axis = 0; axis < 3; ++axis)
      if (std::abs(n(axis)) >= min_cos) offsets[axis].push_back(n(axis) > 0 ? d : -d);
  }
  for (int axis = 0; axis < 3; ++axis) {
    auto& v = offsets[axis];
    if (v.empty()) continue;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    out[axis] = {*mid, v.size()};
  }
  return out;
}

}  // namespace artslam
