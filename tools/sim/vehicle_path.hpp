#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "tools/sim/terrain.hpp"

namespace artslam::sim {

// The vehicle's drive: the route with rounded corners, a speed profile that slows for turns, and the
// pose at any time, with roll and pitch following the ground.
class VehiclePath {
 public:
  // Drives `length` metres of `corners` in `duration` seconds (cruise speed solved for), with corners
  // rounded to `corner_radius`.
  VehiclePath(const std::vector<Eigen::Vector2d>& corners, double length, double duration, const Terrain& terrain,
              double sensor_height, double corner_radius = 10.0);

  // Pose of the LiDAR (x forward, y left, z up) in ENU at time t seconds after the start. The vehicle stands
  // before the start and after the end, unless `extended`: it then drives on at its first (last) speed along the
  // route's first (last) street, as a sweep stamped at its start or end needs beyond the drive.
  Eigen::Isometry3d lidar_pose(double t, bool extended = false) const;
  double distance_at(double t, bool extended = false) const;  // metres driven
  double cruise_speed() const { return cruise_; }
  double length() const { return length_; }

 private:
  struct Piece {
    bool arc;
    Eigen::Vector2d a, b;       // line: from a to b
    Eigen::Vector2d center;     // arc
    double radius, angle0, sweep;  // arc: start angle and signed sweep
    double s0, len;
  };
  void point_at(double s, Eigen::Vector2d& p, double& heading) const;

  const Terrain& terrain_;
  double sensor_height_;
  std::vector<Piece> pieces_;
  double length_ = 0, cruise_ = 0;
  double ds_ = 0.25;
  std::vector<double> time_of_s_;  // time at s = k * ds_
};

}  // namespace artslam::sim
