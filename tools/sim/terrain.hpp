#pragma once
#include <Eigen/Core>
#include <vector>

namespace artslam::sim {

// Smooth ground: a sum of Gaussian hills plus ramps (a linear grade between two smooth knees),
// so that ground is never one plane and at least one street climbs 5-8 %.
struct Hill {
  Eigen::Vector2d center;
  double height = 0.0;  // metres (negative: a dip)
  double sigma = 100.0;
};

struct Ramp {
  Eigen::Vector2d start;      // where the climb begins
  Eigen::Vector2d direction;  // unit, uphill
  double length = 60.0;       // metres of climb
  double grade = 0.065;       // rise / run on the straight part
  double knee = 8.0;          // metres over which the grade eases in and out
};

class Terrain {
 public:
  Terrain() = default;
  Terrain(std::vector<Hill> hills, std::vector<Ramp> ramps);

  double height(double x, double y) const;
  Eigen::Vector2d gradient(double x, double y) const;
  Eigen::Vector3d normal(double x, double y) const;
  // An upper bound of |∇h| anywhere, for safe ray marching.
  double max_slope() const { return max_slope_; }
  double min_height() const { return min_h_; }
  double max_height() const { return max_h_; }

  // Distance along the unit ray to the ground, if it meets it within max_range.
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range, double& t) const;

  const std::vector<Ramp>& ramps() const { return ramps_; }

  // Samples the height on a grid over [lo, hi] so that ray casting reads memory instead of evaluating
  // exponentials (bilinear between samples: sub-millimetre from the analytic surface at 1 m).
  void build_cache(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double resolution);

 private:
  double cached_height(double x, double y) const;

  std::vector<Hill> hills_;
  std::vector<Ramp> ramps_;
  double max_slope_ = 0.0, min_h_ = 0.0, max_h_ = 0.0;
  std::vector<float> cache_;
  Eigen::Vector2d cache_lo_ = Eigen::Vector2d::Zero();
  double cache_res_ = 1.0;
  int cache_nx_ = 0, cache_ny_ = 0;
};

}  // namespace artslam::sim
