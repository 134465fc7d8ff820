#pragma once
#include <CLI/CLI.hpp>

#include "core/io/dataset.hpp"
#include "core/io/extrinsics.hpp"
#include "storage/ros2_sqlite_bag.hpp"

namespace artslam::cli {

// How a command reads a drive: which streams of a bag (each defaults to the one topic of its type), and the
// GPS/IMU unit's place on the LiDAR when the recording does not say it (or says it wrong).
struct DriveOptions {
  DatasetTopics topics;
  std::string extrinsics;  // a YAML file (core/io/extrinsics.hpp); overrides the recording's
};

inline void add_drive_options(CLI::App& cmd, DriveOptions& o) {
  cmd.add_option("--lidar-topic", o.topics.lidar, "Bag topic of the scans (sensor_msgs/PointCloud2)");
  cmd.add_option("--gps-topic", o.topics.gps, "Bag topic of the GPS (sensor_msgs/NavSatFix)");
  cmd.add_option("--imu-topic", o.topics.imu, "Bag topic of the IMU (sensor_msgs/Imu)");
  cmd.add_option("--extrinsics", o.extrinsics,
                 "YAML with T_lidar_imu (translation, rotation or rpy_deg): the GPS/IMU lever arm when the drive has none");
}

// A drive as every command opens it: any format (a ROS 2 .db3 through the store's SQLite), a bag's streams
// as the options name them, the extrinsics file over what the recording says (a warning when they differ).
inline Dataset open_drive(const std::filesystem::path& path, const DriveOptions& o) {
  Dataset d = open_dataset(path, o.topics, storage::bag_openers());
  if (!o.extrinsics.empty()) {
    const Eigen::Isometry3d T = read_extrinsics_yaml(o.extrinsics);
    if (d.T_lidar_imu && !d.T_lidar_imu->isApprox(T, 1e-6))
      d.warnings.push_back(o.extrinsics + ": T_lidar_imu replaces the one the drive gives (they differ)");
    d.T_lidar_imu = T;
  }
  return d;
}

}  // namespace artslam::cli
