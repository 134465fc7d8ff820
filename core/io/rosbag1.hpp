#pragma once
#include <filesystem>
#include <string>

#include "core/io/dataset.hpp"

namespace artslam {

// A ROS 1 bag (format 2.0; bz2 or lz4 chunks) read through Debian's rosbag storage library: the scans
// (sensor_msgs/PointCloud2) in header-stamp order, GPS (NavSatFix), IMU (Imu) and the LiDAR-to-IMU extrinsics
// from /tf_static. Topics are chosen automatically when there is exactly one of a type, else named in
// `topics` (an error lists the candidates). Throws IoError naming the bag (and the topic and message index).
Dataset open_ros1_bag(const std::filesystem::path& file, const DatasetTopics& topics = {});

}  // namespace artslam
