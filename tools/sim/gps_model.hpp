#pragma once
#include <Eigen/Geometry>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/io/oxts.hpp"
#include "tools/sim/sim_config.hpp"

namespace artslam::sim {

// What an OXTS GPS/INS unit would have reported along the drive, and how wrong its positions are.
struct GpsTrack {
  std::vector<OxtsRecord> records;
  std::vector<Eigen::Vector3d> error_enu;  // reported minus true position of the unit, m
  std::vector<bool> degraded;              // inside the outage
};

// Positions carry white noise plus a slowly drifting (Gauss-Markov) bias; one stretch of the drive
// is an outage with degraded fixes. Orientation, velocities, accelerations and rates come from the
// true motion of the unit (finite differences), with small noise on the angles.
GpsTrack simulate_gps(const std::vector<Eigen::Isometry3d>& lidar_poses_enu, const std::vector<double>& times,
                      const SimConfig& config, const EnuFrame& frame);

// X_lidar = T_lidar_imu · X_imu for the configured mounting.
Eigen::Isometry3d lidar_from_imu(const SimConfig& config);

}  // namespace artslam::sim
