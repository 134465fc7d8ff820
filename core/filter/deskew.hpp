#pragma once
#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/registration/lie.hpp"
#include "core/types/point_cloud.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

// Deskewing (issue 15). A spinning LiDAR takes the points of one scan over a whole sweep while the vehicle moves:
// point i is measured in the sensor frame at time τᵢ (PointCloud::time, seconds from the scan's stamp). Deskewing
// moves every point into the sensor frame at the stamp, p' = T(τᵢ) p, with T(τ) the sensor pose at τ in the
// frame at the stamp. The stamp is the reference whatever the sensor's convention (sweep start for Ouster, end
// for the ROS 1 Velodyne driver, the forward-facing middle for KITTI): the poses the pipeline estimates are
// then the poses at the stamps, as the ground truth of a drive is.

// The sensor's motion over a sweep: a piecewise constant twist ξ = [ω, v] (rad/s, m/s, in the moving sensor
// frame), so that T(τ) = exp(τ ξ) while one piece lasts.
struct SweepMotion {
  std::vector<double> knots;     // s from the stamp, increasing: where the twist changes
  std::vector<Vector6d> twists;  // knots.size() + 1 pieces: before knots[0], between knots, after the last
};

// Whether `mode` deskews this cloud: auto when its points carry times that are not all equal, on whenever
// they carry times, off never.
bool wants_deskew(const PointCloud& cloud, DeskewMode mode);

// The earliest and latest point time; (0, 0) without times.
std::pair<double, double> time_span(const PointCloud& cloud);

// Constant velocity (what the tracker's guess assumes): the motion T_prev_curr between the previous scan's stamp
// and this one, dt seconds apart, continued through the sweep as one twist log(T_prev_curr) / dt.
SweepMotion constant_velocity_sweep(const Eigen::Isometry3d& motion, double dt);

// The IMU's rotation over the sweep [stamp + t0, stamp + t1]: the gyro's rate (IMU frame, turned into the LiDAR
// frame by R_lidar_imu), linear between samples and held beyond the first and last, averaged over each interval
// between samples; the velocity (LiDAR frame, m/s) comes from constant velocity. `samples` in stamp order, not
// empty.
SweepMotion imu_sweep(const std::vector<ImuSample>& samples, double stamp, double t0, double t1,
                      const Eigen::Matrix3d& R_lidar_imu, const Eigen::Vector3d& velocity);

// The motion over a scan's sweep (points timed t0 .. t1 from `stamp`): constant velocity from `motion`, the
// motion T_prev_curr over dt seconds; with the gyro's rotation instead when `imu` covers the sweep (a sample at
// most one sweep length before its first point and one at most that after its last).
SweepMotion sweep_motion(const Eigen::Isometry3d& motion, double dt, const std::vector<ImuSample>& imu, double stamp,
                         double t0, double t1, const Eigen::Matrix3d& R_lidar_imu);

// T(τ): the sensor pose at τ in the frame at the stamp.
Eigen::Isometry3d pose_at(const SweepMotion& motion, double tau);

// Every point moved to the frame at the stamp. The result carries no times: its points are all as if taken at
// the stamp. Bit-identical at any thread count (each point on its own).
PointCloud deskew(const PointCloud& cloud, const SweepMotion& motion);

}  // namespace artslam
