#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>

#include "core/config/slam_config.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/point_cloud.hpp"

namespace artslam {

struct FloorStats {
  std::size_t points_in = 0;
  std::size_t after_clip = 0;           // within height_clip_range of the expected ground
  std::size_t after_normal_filter = 0;  // RANSAC's input
  std::size_t inliers = 0;              // points supporting the plane (RANSAC) or fitted (rough terrain)
  int ransac_iterations = 0;
  bool rough_terrain = false;  // the plane is the least-squares fallback's
  double tilt_deg = 0.0;       // angle of the plane's normal from the levelled sensor's vertical
  double ms = 0.0;
};

// The ground plane of a filtered scan (paper §II-F), in the scan's sensor frame:
//  1. level the cloud: p_level = R_y(tilt_deg) · p (undoes the sensor's pitch on its mount);
//  2. keep points with |z_level + sensor_height| <= height_clip_range;
//  3. normal filter: drop points whose local normal is more than normal_filter_angle_deg from
//     vertical (walls, car sides);
//  4. RANSAC plane (ransac_distance, ransac_max_iterations, fixed seed) refined by least squares on
//     its inliers; accepted with at least min_points inliers and a tilt <= max_floor_tilt_deg;
//  5. rough terrain fallback, if 4 found no plane: the points of 3 within rough_terrain_radius of the
//     sensor (horizontally), a closed-form least-squares height fit, if there are min_points of them
//     and the tilt is acceptable.
// Coefficients (a, b, c, d): a·x + b·y + c·z + d = 0, unit normal pointing up (c > 0 as long as
// |tilt_deg| + max_floor_tilt_deg < 90), stamped with `stamp` and `seq`. nullopt when there is no
// floor, or when config.enabled is false. Slope changes are the graph builder's business, not this.
std::optional<FloorCoeffs> detect_floor(const PointCloud& filtered, const FloorConfig& config, double stamp,
                                        std::uint64_t seq, FloorStats* stats = nullptr);

}  // namespace artslam
