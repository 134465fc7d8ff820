// The ROS 2 (CDR) forms of the messages of core/io/ros_messages.hpp, field by field as their .msg files
// declare them (sensor_msgs, geometry_msgs, tf2_msgs of Humble and later).
#include "core/io/cdr.hpp"
#include "core/io/ros_messages.hpp"

namespace artslam {

namespace {

double header(CdrReader& r, std::string* frame_id) {
  const auto sec = r.read<std::int32_t>("header.stamp.sec");
  const auto nanosec = r.read<std::uint32_t>("header.stamp.nanosec");
  std::string frame = r.string("header.frame_id");
  if (frame_id) *frame_id = std::move(frame);
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nanosec);
}

Eigen::Vector3d vector3(CdrReader& r, const char* field) {
  const double x = r.read<double>(field), y = r.read<double>(field), z = r.read<double>(field);
  return {x, y, z};
}

Eigen::Quaterniond quaternion(CdrReader& r, const char* field) {
  const double x = r.read<double>(field), y = r.read<double>(field), z = r.read<double>(field), w = r.read<double>(field);
  return {w, x, y, z};
}

template <std::size_t N>
std::array<double, N> doubles(CdrReader& r, const char* field) {
  std::array<double, N> a{};
  for (auto& v : a) v = r.read<double>(field);
  return a;
}

}  // namespace

double header_stamp_from_cdr(std::span<const std::uint8_t> cdr, std::string* frame_id) {
  CdrReader r(cdr);
  return header(r, frame_id);
}

PointCloud2Msg pointcloud2_from_cdr(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  PointCloud2Msg m;
  m.stamp = header(r, &m.frame_id);
  m.height = r.read<std::uint32_t>("height");
  m.width = r.read<std::uint32_t>("width");
  const auto n = r.sequence("fields", 13);  // name length, offset, datatype, count: 13 bytes at least
  m.fields.resize(n);
  for (auto& f : m.fields) {
    f.name = r.string("fields.name");
    f.offset = r.read<std::uint32_t>("fields.offset");
    f.datatype = r.read<std::uint8_t>("fields.datatype");
    f.count = r.read<std::uint32_t>("fields.count");
  }
  m.is_bigendian = r.read<std::uint8_t>("is_bigendian") != 0;
  m.point_step = r.read<std::uint32_t>("point_step");
  m.row_step = r.read<std::uint32_t>("row_step");
  m.data = r.bytes("data");
  return m;  // is_dense (a byte after the data) says nothing the reader needs: non-finite points are dropped anyway
}

NavSatFixMsg navsatfix_from_cdr(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  NavSatFixMsg m;
  m.stamp = header(r, &m.frame_id);
  m.status = r.read<std::int8_t>("status.status");
  m.service = r.read<std::uint16_t>("status.service");
  m.latitude = r.read<double>("latitude");
  m.longitude = r.read<double>("longitude");
  m.altitude = r.read<double>("altitude");
  m.position_covariance = doubles<9>(r, "position_covariance");
  m.position_covariance_type = r.read<std::uint8_t>("position_covariance_type");
  return m;
}

ImuMsg imu_from_cdr(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  ImuMsg m;
  m.stamp = header(r, &m.frame_id);
  m.orientation = quaternion(r, "orientation");
  m.orientation_covariance0 = doubles<9>(r, "orientation_covariance")[0];
  m.angular_velocity = vector3(r, "angular_velocity");
  doubles<9>(r, "angular_velocity_covariance");
  m.linear_acceleration = vector3(r, "linear_acceleration");
  return m;  // linear_acceleration_covariance: not used
}

std::vector<StaticTransform> tf_message_from_cdr(std::span<const std::uint8_t> cdr) {
  CdrReader r(cdr);
  // A TransformStamped: header (8 + 4), child frame (4), 7 doubles: 72 bytes at least.
  const auto n = r.sequence("transforms", 72);
  std::vector<StaticTransform> out(n);
  for (auto& t : out) {
    header(r, &t.parent);
    t.child = r.string("transforms.child_frame_id");
    const Eigen::Vector3d p = vector3(r, "transforms.transform.translation");
    const Eigen::Quaterniond q = quaternion(r, "transforms.transform.rotation");
    if (q.norm() < 1e-9) throw CdrError("transforms.transform.rotation: a zero quaternion");
    t.T = Eigen::Translation3d(p) * q.normalized();
  }
  return out;
}

}  // namespace artslam
