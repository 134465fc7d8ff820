#pragma once
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/io/cloud_io.hpp"
#include "core/io/point_times.hpp"
#include "core/types/point_cloud.hpp"
#include "core/types/sensors.hpp"

// The ROS messages a drive is made of, as plain structs whatever the bag format that carried them (ROS 1
// serialisation through Debian's rosbag, ROS 2 CDR through ours), and their conversion to the project's types.

namespace artslam {

struct PointField2 {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;  // sensor_msgs/PointField: INT8 1, UINT8 2, INT16 3, UINT16 4, INT32 5, UINT32 6, FLOAT32 7, FLOAT64 8
  std::uint32_t count = 1;
};

struct PointCloud2Msg {
  double stamp = 0;  // header stamp, seconds
  std::string frame_id;
  std::uint32_t height = 0, width = 0;
  std::vector<PointField2> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::span<const std::uint8_t> data;
};

// How a cloud's points carry their times (core/io/point_times.hpp).
PointTimeSpec point_time_field(const std::vector<PointField2>& fields);

// The points (x, y, z float32 or float64; intensity from `intensity`, `reflectivity` or `i` as float32, uint8 or
// uint16; per-point time, relative to the stamp, when a time field is there). Non-finite points are dropped and
// counted. Throws IoError naming `name` when fields are missing, of a type it cannot read, outside the point
// record, or the data is shorter than width × height points.
PointCloudPtr cloud_from_pointcloud2(const PointCloud2Msg& msg, const std::string& name, CloudReadReport* report = nullptr);

struct NavSatFixMsg {
  double stamp = 0;
  std::string frame_id;
  std::int8_t status = -1;  // NavSatStatus: NO_FIX -1, FIX 0, SBAS_FIX 1, GBAS_FIX 2
  std::uint16_t service = 0;
  double latitude = 0, longitude = 0, altitude = 0;
  std::array<double, 9> position_covariance{};  // ENU, row-major, m²
  std::uint8_t position_covariance_type = 0;     // UNKNOWN 0, APPROXIMATED 1, DIAGONAL_KNOWN 2, KNOWN 3
};
// Unknown covariance stays unknown (NaN): the back end then uses its configured sigmas.
GpsFix gps_fix_from(const NavSatFixMsg& msg);

struct ImuMsg {
  double stamp = 0;
  std::string frame_id;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double orientation_covariance0 = -1;  // −1: no orientation
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
};
ImuSample imu_sample_from(const ImuMsg& msg);

// One transform of /tf_static: X_parent = T · X_child.
struct StaticTransform {
  std::string parent, child;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};
// T_to_from through the tree of static transforms (each usable either way), or nullopt when they are not linked.
std::optional<Eigen::Isometry3d> static_transform(const std::vector<StaticTransform>& transforms, const std::string& to,
                                                  const std::string& from);

// ROS 2 messages (CDR, core/io/cdr.hpp) as the structs above; throw CdrError naming the field. The cloud's
// data points into `cdr`.
PointCloud2Msg pointcloud2_from_cdr(std::span<const std::uint8_t> cdr);
NavSatFixMsg navsatfix_from_cdr(std::span<const std::uint8_t> cdr);
ImuMsg imu_from_cdr(std::span<const std::uint8_t> cdr);
std::vector<StaticTransform> tf_message_from_cdr(std::span<const std::uint8_t> cdr);
// Just the std_msgs/Header every one of them starts with: its stamp, seconds (the frame into `frame_id`).
double header_stamp_from_cdr(std::span<const std::uint8_t> cdr, std::string* frame_id = nullptr);

}  // namespace artslam
