#pragma once
#include <Eigen/Geometry>
#include <optional>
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

// The velocity through a sweep: the twist at the stamp and its change per second (in the moving sensor frame, where
// a steady turn keeps it constant). Constant velocity has no change; the tracker measures one between sweeps.
struct SweepTwist {
  Vector6d at_stamp = Vector6d::Zero();
  Vector6d change = Vector6d::Zero();  // per second
};

// Constant velocity: the motion T_prev_curr between the previous scan's stamp and this one, dt seconds apart, as
// the twist log(T_prev_curr) / dt.
SweepTwist constant_twist(const Eigen::Isometry3d& motion, double dt);

// The motion over a sweep (points timed t0 .. t1 from `stamp`): the twist, in pieces short enough that a changing
// one is followed to well under a millimetre; its rotation from the gyro instead when `imu` (stamp order) covers
// the sweep (a sample at most one sweep length before its first point and one at most that after its last): the
// rate, turned into the LiDAR frame by R_lidar_imu, is linear between samples and averaged over each piece.
SweepMotion sweep_motion(const SweepTwist& twist, const std::vector<ImuSample>& imu, double stamp, double t0,
                         double t1, const Eigen::Matrix3d& R_lidar_imu);

// Whether `imu` (stamp order) has a sample at most (to - from) before `from` and one at most that after `to`: the
// gyro is known over [from, to].
bool imu_covers(const std::vector<ImuSample>& imu, double from, double to);

// The twist [ω, v] that carries pose `a` (at time `from`) to pose `b` (at `to`) with a constant velocity v in the
// moving sensor frame: a constant twist, or while the sensor turns as the gyro says, when `imu` covers the
// interval (then v solves ∫R(t) dt · v = a⁻¹b's translation, so a turn ending mid-interval adds no sideways
// velocity). ω is the mean rate. `to` > `from`.
Vector6d interval_twist(const Eigen::Isometry3d& a, double from, const Eigen::Isometry3d& b, double to,
                        const std::vector<ImuSample>& imu, const Eigen::Matrix3d& R_lidar_imu);

// With the IMU's accelerometer too (every sample with its orientation, which gives gravity): the LiDAR's motion
// through the sweep (points timed t0 .. t1 from `stamp`) from the IMU's inertial motion since pose `a` at `from`,
// the IMU's velocity there fixed so that the LiDAR reaches pose `b` at `to` (∫R(t)v(t)dt = a⁻¹b's translation);
// the lever arm from T_lidar_imu (X_lidar = T · X_imu). nullopt when the IMU does not cover [from, stamp + t1],
// lacks orientations, or has fewer than two samples inside the sweep (it does not resolve it). `to` > `from`.
std::optional<SweepMotion> inertial_sweep(const Eigen::Isometry3d& a, double from, const Eigen::Isometry3d& b,
                                          double to, const std::vector<ImuSample>& imu, double stamp, double t0,
                                          double t1, const Eigen::Isometry3d& T_lidar_imu);

// Constant velocity alone: one piece, exp(τ log(T_prev_curr) / dt).
SweepMotion constant_velocity_sweep(const Eigen::Isometry3d& motion, double dt);

// T(τ): the sensor pose at τ in the frame at the stamp.
Eigen::Isometry3d pose_at(const SweepMotion& motion, double tau);

// Every point moved to the frame at the stamp. The result carries no times: its points are all as if taken at
// the stamp. Bit-identical at any thread count (each point on its own). `rotations`, when given, receives each
// point's rotation R(τᵢ) (what turns its neighbourhood's shape: registration/prepared_cloud.hpp prepare_moved).
PointCloud deskew(const PointCloud& cloud, const SweepMotion& motion, std::vector<Eigen::Matrix3d>* rotations = nullptr);

}  // namespace artslam
