#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

#include "core/io/trajectory_io.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

// One OXTS RT3003 packet as KITTI raw stores it: 30 values a line (oxts/dataformat.txt).
struct OxtsRecord {
  double lat = 0, lon = 0, alt = 0;     // deg, deg, m
  double roll = 0, pitch = 0, yaw = 0;  // rad; yaw 0 = east, counter-clockwise
  double vn = 0, ve = 0, vf = 0, vl = 0, vu = 0;
  double ax = 0, ay = 0, az = 0, af = 0, al = 0, au = 0;
  double wx = 0, wy = 0, wz = 0, wf = 0, wl = 0, wu = 0;
  double pos_accuracy = 0, vel_accuracy = 0;
  int navstat = 0, numsats = 0, posmode = 0, velmode = 0, orimode = 0;
};

// Parses one line; throws IoError naming file and line on too few fields or non-numbers.
OxtsRecord parse_oxts_line(const std::string& line, const std::filesystem::path& file, std::size_t line_no);
OxtsRecord read_oxts_file(const std::filesystem::path& file);

// OXTS position mode (NCOM "PosMode") to our quality scale.
GpsStatus gps_status_from_posmode(int posmode);

// A GPS fix from a packet: covariance from pos_accuracy (the 1σ north/east accuracy); vertical
// accuracy is not reported, so it is taken as twice the horizontal, as GNSS geometry typically gives.
GpsFix gps_fix_from_oxts(const OxtsRecord& r, double stamp);

// IMU sample: accelerations and rates in the IMU frame, orientation R = Rz(yaw)·Ry(pitch)·Rx(roll) in ENU.
ImuSample imu_sample_from_oxts(const OxtsRecord& r, double stamp);

// LiDAR poses from OXTS packets as the KITTI devkit computes them (convertOxtsToPose: Mercator
// with scale cos(lat₀)), relative to the first packet: T_velo0_veloi = T_velo_imu · T_imu0_imui · T_velo_imu⁻¹.
Trajectory lidar_poses_from_oxts(const std::vector<OxtsRecord>& records, const Eigen::Isometry3d& T_velo_imu);

}  // namespace artslam
