#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>

#include "core/floor/plane_fit.hpp"

namespace artslam {

struct RansacParams {
  double distance = 0.1;          // m; a point is an inlier if this close to the plane
  int max_iterations = 1000;      // upper bound; the loop ends earlier once 99 % sure (adaptive)
  double max_tilt_rad = 1.5707963267948966;  // hypotheses whose normal is farther from +z are skipped
  std::uint64_t seed = 0x5EEDF100Bull;  // fixed: the same points give the same plane, run after run
};

struct RansacResult {
  Plane plane;              // refined by total least squares on the inliers
  std::size_t inliers = 0;  // points within `distance` of the refined plane
  int iterations = 0;
};

// RANSAC plane: 3-point hypotheses scored by MSAC (sum of squared distances truncated at `distance`),
// then refined by total least squares on the inliers of a narrowing band. Hypotheses steeper than
// max_tilt_rad are skipped, so a wall cannot win over a slightly smaller floor. nullopt if no
// acceptable hypothesis was found.
std::optional<RansacResult> ransac_plane(std::span<const Eigen::Vector3f> points, const RansacParams& params);

}  // namespace artslam
