#pragma once
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/geo/enu_frame.hpp"

namespace artslam::sim {

// Routes through the town (issue 3): a loop with revisits, a long drive that never revisits, a hilly
// drive over the ramp, and a drive through open land where geometry is weak.
enum class Scenario { kLoop, kNoLoop, kHills, kSparse };
enum class LidarModel { kVlp16, kHdl64, kOs128 };
// Which time of its sweep a scan's stamp names: the start (Ouster), the forward-facing middle (KITTI), the end
// (the ROS 1 Velodyne driver stamps a scan with its last packet).
enum class SweepStamp { kStart, kMiddle, kEnd };

Scenario parse_scenario(const std::string& name);  // throws std::invalid_argument listing the choices
LidarModel parse_lidar_model(const std::string& name);
SweepStamp parse_sweep_stamp(const std::string& name);
std::string to_string(Scenario s);
std::string to_string(LidarModel m);
std::string to_string(SweepStamp s);
double stamp_fraction(SweepStamp s);  // 0, 0.5, 1: where in the sweep the stamp lies

struct SimConfig {
  Scenario scenario = Scenario::kLoop;
  std::size_t frames = 100;
  double rate_hz = 10.0;
  double length_m = 0.0;   // route length; 0 = frames / rate_hz * speed_mps
  double speed_mps = 8.0;  // mean speed when length_m is 0
  std::uint64_t seed = 1;
  // Several drives through one town (issue 17): a town seed of its own makes the town independent of the drive
  // (its blocks town_block_m, its extent the loop route's 2×1 blocks and a ring around them), the route one of
  // the eight mirror/reverse images of the loop route (route_variant bits: 1 mirror east-west, 2 mirror
  // north-south, 4 driven backwards: different starts and directions), and the truth of every drive in the
  // town's one ENU frame. 0: the town follows the drive (seed and route length), as before. Loop scenario only.
  std::uint64_t town_seed = 0;
  double town_block_m = 80.0;
  int route_variant = 0;
  // Scene changes between drives (0: the town as built): each parked car is kept, removed or moved a few metres
  // along its kerb, and new objects (vans, containers) stand at kerbs, all decided by this seed alone.
  std::uint64_t scene_seed = 0;
  bool gps = true;  // false: the OXTS packets carry no position (posmode 0), the INS attitude stays

  LidarModel lidar = LidarModel::kHdl64;
  double max_range = 120.0;     // m
  double min_range = 0.9;       // m
  double range_noise = 0.02;    // m, 1σ
  double dropout = 0.02;        // probability a return is lost, before range/reflectance effects
  bool motion_distortion = false;  // points of a sweep taken along the motion (KITTI scans are compensated)
  // Rolling sweep (issue 15): as motion_distortion, stamped at `sweep_stamp` of the sweep, and each point's time
  // (s from its scan's stamp) written beside the scan (velodyne_points/point_times/*.bin), so deskewing is
  // measured against exact truth.
  bool rolling_sweep = false;
  SweepStamp sweep_stamp = SweepStamp::kStart;
  double sensor_height = 1.73;  // m above the ground, along the vehicle's up axis

  GeoPoint origin{45.478, 9.227, 130.0};  // ENU origin (the route start, on the ground)
  double gps_white_sigma = 0.05;   // m, 1σ horizontal white noise (vertical 1.5x)
  double gps_bias_sigma = 0.25;    // m, 1σ of the slowly drifting bias (Gauss-Markov)
  double gps_bias_tau = 60.0;      // s, bias correlation time
  double gps_vertical_factor = 1.5;  // vertical error sigmas (white and bias) over the horizontal ones
  // The accuracy the receiver reports (pos_accuracy), m; 0 = its true one. Smaller: an overconfident GPS.
  double gps_stated_sigma = 0.0;
  // OXTS packets (GPS + INS) per second; 0 = one per scan, at its stamp (KITTI raw "sync"). A rolling sweep's
  // deskew wants the gyro within the sweep: real INS/IMUs report at 100 Hz and more.
  double imu_rate_hz = 0.0;
  bool gps_outage = true;          // one stretch of degraded fixes
  double outage_sigma = 2.5;       // m, 1σ during the outage
  // X_lidar = T_lidar_imu · X_imu; the GPS/IMU unit sits behind and below the LiDAR, as on KITTI.
  Eigen::Vector3d imu_in_lidar{-0.81, 0.32, -0.80};

  std::size_t threads = 0;  // 0 = all cores
};

}  // namespace artslam::sim
