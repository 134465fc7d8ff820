#include "core/floor/ransac.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace artslam {

namespace {

std::size_t count_inliers(std::span<const Eigen::Vector3f> points, const Plane& plane, double distance) {
  std::size_t n = 0;
  for (const auto& p : points) n += std::abs(plane.distance(p)) <= distance;
  return n;
}

// Iterations after which an all-inlier sample has been drawn with probability 0.99, for inlier
// ratio w: log(1 - 0.99) / log(1 - w³).
double iterations_needed(double w) {
  const double all_inliers = w * w * w;
  if (all_inliers >= 1.0) return 1.0;
  if (all_inliers <= 0.0) return 1e18;
  return std::log(0.01) / std::log1p(-all_inliers);
}

}  // namespace

std::optional<RansacResult> ransac_plane(std::span<const Eigen::Vector3f> points, const RansacParams& params) {
  const std::size_t n = points.size();
  if (n < 3) return std::nullopt;
  // mt19937_64's output is fixed by the standard; `% n` (not a std distribution, whose algorithm is
  // left to the library) keeps the samples identical on every platform.
  std::mt19937_64 rng(params.seed);
  const double min_up = std::cos(params.max_tilt_rad);
  const double t2 = params.distance * params.distance;

  std::optional<Plane> best;
  double best_cost = 0;
  int it = 0;
  double needed = params.max_iterations;
  for (; it < params.max_iterations && it < needed; ++it) {
    const std::size_t i = rng() % n, j = rng() % n, k = rng() % n;
    if (i == j || j == k || i == k) continue;
    const Eigen::Vector3d a = points[i].cast<double>();
    const Eigen::Vector3d ab = points[j].cast<double>() - a, ac = points[k].cast<double>() - a;
    const Eigen::Vector3d normal = ab.cross(ac);
    if (!(normal.norm() > 1e-9)) continue;  // collinear sample
    Plane h;
    h.normal = normal.normalized();
    if (h.normal.z() < 0) h.normal = -h.normal;
    if (h.normal.z() < min_up) continue;
    h.d = -h.normal.dot(a);
    // MSAC score (truncated squared distance) rather than the inlier count: among planes holding
    // about as many points, the one they fit tightly wins, not one tilted across a curb.
    double cost = 0;
    std::size_t count = 0;
    for (const auto& p : points) {
      const double r2 = h.distance(p) * h.distance(p);
      cost += std::min(r2, t2);
      count += r2 <= t2;
    }
    if (!best || cost < best_cost) {
      best = h;
      best_cost = cost;
      needed = iterations_needed(static_cast<double>(count) / static_cast<double>(n));
    }
  }
  if (!best) return std::nullopt;

  // Least squares on the inliers, twice at the RANSAC distance, then twice at half of it: a band as
  // wide as the threshold lets the ground rising away from the vehicle, or a sidewalk, tilt and lift
  // the plane; the narrower band settles it on the densest surface, the road under the vehicle
  // (simulated drives: worst offset 8 -> 3 cm, mean tilt error 0.22 -> 0.16 deg).
  RansacResult result{*best, 0, it};
  std::vector<Eigen::Vector3f> inliers;
  for (const double band : {params.distance, params.distance, params.distance / 2, params.distance / 2}) {
    inliers.clear();
    for (const auto& p : points)
      if (std::abs(result.plane.distance(p)) <= band) inliers.push_back(p);
    const auto refined = fit_plane(inliers);
    if (!refined) break;
    result.plane = *refined;
  }
  result.inliers = count_inliers(points, result.plane, params.distance);
  return result;
}

}  // namespace artslam
