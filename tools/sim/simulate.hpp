#pragma once
#include <cstddef>
#include <filesystem>
#include <functional>

#include <memory>
#include <vector>

#include "tools/sim/sim_config.hpp"
#include "tools/sim/town.hpp"
#include "tools/sim/vehicle_path.hpp"

namespace artslam::sim {

// Everything about a drive but its scans: the town, the path, and the LiDAR pose (ENU) of each frame.
struct DrivePlan {
  Town town;
  std::shared_ptr<const VehiclePath> path;
  std::vector<double> times;  // seconds from the first frame
  std::vector<Eigen::Isometry3d> poses;
  double length_m = 0;
};

DrivePlan plan_drive(const SimConfig& config);

struct SimSummary {
  std::size_t frames = 0;
  std::size_t points = 0;    // total over all scans
  double length_m = 0;       // driven
  double cruise_speed = 0;   // m/s
  double seconds = 0;        // wall time of the simulation
  double frames_per_second = 0;
};

// Simulates a drive and writes it as a KITTI raw drive folder:
//   DIR/velodyne_points/{data/*.bin, timestamps.txt, timestamps_start.txt, timestamps_end.txt}
//     and with the rolling sweep point_times/*.bin (core/io/cloud_io.hpp: write_point_times)
//   DIR/oxts/{data/*.txt, timestamps.txt, dataformat.txt}
//   DIR/calib_imu_to_velo.txt, DIR/calib_velo_to_cam.txt
//   DIR/groundtruth/{poses_lidar_kitti.txt, poses_lidar_enu_kitti.txt, origin.txt, gps_error.txt, town.svg,
//                    sim_config.txt}
// progress(done, total) is called as frames complete (from one thread at a time).
SimSummary simulate_drive(const SimConfig& config, const std::filesystem::path& dir,
                          const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace artslam::sim
