#include "core/floor/floor_detector.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/floor/normal_filter.hpp"
#include "core/floor/plane_fit.hpp"
#include "core/floor/ransac.hpp"

namespace artslam {

namespace {

double deg2rad(double deg) { return deg * std::numbers::pi / 180.0; }
double tilt_of(const Plane& p) { return std::acos(std::min(1.0, p.normal.z())); }  // normal is up

std::optional<Plane> ransac_floor(const std::vector<Eigen::Vector3f>& candidates, const FloorConfig& config,
                                  FloorStats& s) {
  if (candidates.size() < static_cast<std::size_t>(config.min_points)) return std::nullopt;
  RansacParams params;
  params.distance = config.ransac_distance;
  params.max_iterations = config.ransac_max_iterations;
  params.max_tilt_rad = deg2rad(config.max_floor_tilt_deg);
  const auto found = ransac_plane(candidates, params);
  if (!found) return std::nullopt;
  s.ransac_iterations = found->iterations;
  s.inliers = found->inliers;
  if (found->inliers < static_cast<std::size_t>(config.min_points)) return std::nullopt;
  if (tilt_of(found->plane) > deg2rad(config.max_floor_tilt_deg)) return std::nullopt;  // refined past it
  return found->plane;
}

// Rough terrain (paper): no plane explains enough points, so fit the ground right around the vehicle,
// where big rocks or logs farther away do not reach, in closed form.
std::optional<Plane> rough_terrain_floor(const std::vector<Eigen::Vector3f>& candidates,
                                         const FloorConfig& config, FloorStats& s) {
  const double r2 = config.rough_terrain_radius * config.rough_terrain_radius;
  std::vector<Eigen::Vector3f> near;
  for (const auto& p : candidates)
    if (p.head<2>().cast<double>().squaredNorm() <= r2) near.push_back(p);
  if (near.size() < static_cast<std::size_t>(config.min_points)) return std::nullopt;
  const auto plane = fit_height_plane(near);
  if (!plane || tilt_of(*plane) > deg2rad(config.max_floor_tilt_deg)) return std::nullopt;
  s.rough_terrain = true;
  s.inliers = near.size();
  return plane;
}

}  // namespace

std::optional<FloorCoeffs> detect_floor(const PointCloud& filtered, const FloorConfig& config, double stamp,
                                        std::uint64_t seq, FloorStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  FloorStats s;
  s.points_in = filtered.size();
  std::optional<Plane> plane;
  const Eigen::Matrix3d level = Eigen::AngleAxisd(deg2rad(config.tilt_deg), Eigen::Vector3d::UnitY()).matrix();

  if (config.enabled) {
    // Levelled points near the expected ground only: the ground is a thin slab of the scan.
    std::vector<Eigen::Vector3f> clipped;
    const Eigen::Matrix3f level_f = level.cast<float>();
    for (const auto& p : filtered.points) {
      const Eigen::Vector3f q = level_f * p;
      if (std::abs(static_cast<double>(q.z()) + config.sensor_height) <= config.height_clip_range)
        clipped.push_back(q);
    }
    s.after_clip = clipped.size();
    const std::vector<Eigen::Vector3f> candidates =
        config.normal_filter ? keep_vertical_normals(clipped, deg2rad(config.normal_filter_angle_deg)) : clipped;
    s.after_normal_filter = candidates.size();

    plane = ransac_floor(candidates, config, s);
    if (!plane) plane = rough_terrain_floor(candidates, config, s);
    if (plane) s.tilt_deg = tilt_of(*plane) * 180.0 / std::numbers::pi;
  }

  s.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (stats) *stats = s;
  if (!plane) return std::nullopt;
  // n_level · (R p) + d = (Rᵀ n_level) · p + d: back in the sensor frame, same offset.
  FloorCoeffs floor;
  floor.stamp = stamp;
  floor.scan_seq = seq;
  floor.coeffs << level.transpose() * plane->normal, plane->d;
  return floor;
}

}  // namespace artslam
