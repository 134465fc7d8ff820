#pragma once
#include <CLI/CLI.hpp>

#include "core/io/dataset.hpp"
#include "storage/ros2_sqlite_bag.hpp"

namespace artslam::cli {

// --lidar-topic, --gps-topic, --imu-topic: which streams of a bag to read (each defaults to the one topic of
// its type). Every command that reads a drive takes them.
inline void add_topic_options(CLI::App& cmd, DatasetTopics& topics) {
  cmd.add_option("--lidar-topic", topics.lidar, "Bag topic of the scans (sensor_msgs/PointCloud2)");
  cmd.add_option("--gps-topic", topics.gps, "Bag topic of the GPS (sensor_msgs/NavSatFix)");
  cmd.add_option("--imu-topic", topics.imu, "Bag topic of the IMU (sensor_msgs/Imu)");
}

// A drive as every command opens it: any format (a ROS 2 .db3 through the store's SQLite), a bag's streams
// as the options above name them.
inline Dataset open_drive(const std::filesystem::path& path, const DatasetTopics& topics) {
  return open_dataset(path, topics, storage::bag_openers());
}

}  // namespace artslam::cli
