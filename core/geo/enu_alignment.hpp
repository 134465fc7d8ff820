#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <vector>

namespace artslam {

// The rigid motion T (rotation about the vertical, and a translation) that best maps `source` points onto
// `target` points, least squares: T·source[i] ≈ target[i]. For turning an odometry frame, whose z already
// points up, into ENU from GPS positions. Nothing when the source points span less than `min_spread_m`
// horizontally (the heading would be noise) or there are fewer than 2 pairs.
std::optional<Eigen::Isometry3d> align_yaw_translation(const std::vector<Eigen::Vector3d>& source,
                                                       const std::vector<Eigen::Vector3d>& target,
                                                       double min_spread_m);

}  // namespace artslam
