#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/io/dataset.hpp"
#include "core/io/ros_messages.hpp"

// What every bag format's reader does the same way once its messages are decoded: which topics to read, the
// scans in stamp order, the fields they carry, the LiDAR-to-IMU lever arm from the static transforms.

namespace artslam {

inline constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
inline constexpr const char* kFixType = "sensor_msgs/NavSatFix";
inline constexpr const char* kImuType = "sensor_msgs/Imu";
inline constexpr const char* kTfType = "tf2_msgs/TFMessage";

// A message type's name without ROS 2's "/msg/": "sensor_msgs/msg/Imu" -> "sensor_msgs/Imu".
std::string ros1_type_name(const std::string& type);

// The topic of `type` to read (types: topic -> type, ROS 1 names): the one named (it must exist with that type),
// else the only one; none when not `required`; an error listing the candidates when several.
std::string choose_topic(const std::filesystem::path& file, const std::map<std::string, std::string>& types,
                         const std::string& type, const std::string& wanted, const char* flag, bool required);

// "x:float32 y:float32 …; per-point time: velodyne time; frame velodyne" for artslam info.
std::string describe_fields(const PointCloud2Msg& cloud);

// The scans' order by header stamp (a bag is in receive order; a driver stamps each sweep itself); sets
// d.stamps and warns of repeated stamps, naming the message (`name(k)` of message k).
std::vector<std::size_t> order_by_stamp(Dataset& d, const std::vector<double>& stamps,
                                        const std::function<std::string(std::size_t)>& name);

// GPS fixes and IMU samples that are not finite dropped with a warning (a receiver without a fix writes NaN),
// GPS and IMU in stamp order, the static frames listed, and T_lidar_imu from the IMU's frame (else the GPS's)
// through the static transforms.
void finish_bag_dataset(Dataset& d, const std::string& lidar_frame, const std::string& imu_frame,
                        const std::string& gps_frame, const std::vector<StaticTransform>& transforms);

}  // namespace artslam
