#include "core/io/ros_messages.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <optional>

#include "core/io/io_error.hpp"

namespace artslam {

namespace {

std::size_t size_of(std::uint8_t datatype) {
  switch (datatype) {
    case 1: case 2: return 1;
    case 3: case 4: return 2;
    case 5: case 6: case 7: return 4;
    case 8: return 8;
  }
  return 0;
}

const PointField2* find(const std::vector<PointField2>& fields, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (const auto& f : fields)
      if (f.name == n) return &f;
  return nullptr;
}

template <class T>
T load(const std::uint8_t* p, bool swap) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double value(const std::uint8_t* p, std::uint8_t datatype, bool swap) {
  switch (datatype) {
    case 1: return load<std::int8_t>(p, swap);
    case 2: return load<std::uint8_t>(p, swap);
    case 3: return load<std::int16_t>(p, swap);
    case 4: return load<std::uint16_t>(p, swap);
    case 5: return load<std::int32_t>(p, swap);
    case 6: return load<std::uint32_t>(p, swap);
    case 7: return load<float>(p, swap);
    case 8: return load<double>(p, swap);
  }
  return 0;
}

}  // namespace

PointTimeSpec point_time_field(const std::vector<PointField2>& fields) {
  std::vector<NamedField> named;
  for (const auto& f : fields) named.push_back({f.name, f.datatype});
  return find_point_time_field(named);
}

PointCloudPtr cloud_from_pointcloud2(const PointCloud2Msg& msg, const std::string& name, CloudReadReport* report) {
  const auto* fx = find(msg.fields, {"x"});
  const auto* fy = find(msg.fields, {"y"});
  const auto* fz = find(msg.fields, {"z"});
  if (!fx || !fy || !fz) throw IoError(name, "the point cloud has no x, y, z fields");
  for (const auto* f : {fx, fy, fz})
    if (f->datatype != 7 && f->datatype != 8) throw IoError(name, "field '" + f->name + "' must be float32 or float64");
  const auto* fi = find(msg.fields, {"intensity", "reflectivity", "i"});
  if (fi && fi->datatype != 7 && fi->datatype != 2 && fi->datatype != 4) fi = nullptr;  // a type we do not read
  const PointTimeSpec time_spec = point_time_field(msg.fields);
  const PointField2* ft = time_spec.kind == PointTimeField::kNone ? nullptr : &msg.fields[time_spec.field];
  for (const auto* f : {fx, fy, fz, fi, ft})
    if (f && (size_of(f->datatype) == 0 || std::uint64_t{f->offset} + size_of(f->datatype) > msg.point_step))
      throw IoError(name, "field '" + f->name + "' lies outside the point record (point_step " +
                              std::to_string(msg.point_step) + ")");
  const std::uint64_t n = std::uint64_t{msg.width} * msg.height;
  const std::uint64_t row = std::max<std::uint64_t>(msg.row_step, std::uint64_t{msg.width} * msg.point_step);
  // Divided, not multiplied: height × row_step can wrap past 2^64 (found by fuzz_bags).
  if (n > 0 && (msg.point_step == 0 || row > msg.data.size() || msg.height > msg.data.size() / row))
    throw IoError(name, "data holds " + std::to_string(msg.data.size()) + " bytes, less than " + std::to_string(msg.height) +
                            " rows of " + std::to_string(row) + " bytes (" + std::to_string(msg.width) + " points each)");
  const bool swap = msg.is_bigendian;  // hosts here are little-endian
  auto cloud = std::make_shared<PointCloud>();
  cloud->reserve(static_cast<std::size_t>(n), fi != nullptr);
  if (ft) cloud->time.reserve(static_cast<std::size_t>(n));
  std::size_t dropped = 0;
  // No points, however many empty rows it claims (4 billion rows of width 0 spun here: fuzz_bags).
  for (std::uint32_t r = 0; n > 0 && r < msg.height; ++r)
    for (std::uint32_t c = 0; c < msg.width; ++c) {
      const std::uint8_t* rec = msg.data.data() + r * row + std::uint64_t{c} * msg.point_step;
      const double x = value(rec + fx->offset, fx->datatype, swap), y = value(rec + fy->offset, fy->datatype, swap),
                   z = value(rec + fz->offset, fz->datatype, swap);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++dropped;
        continue;
      }
      cloud->points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (fi) {
        const double v = value(rec + fi->offset, fi->datatype, swap);
        cloud->intensity.push_back(std::isfinite(v) ? static_cast<float>(v) : 0.f);
      }
      if (ft) {
        const double t = point_time_seconds(time_spec.kind, value(rec + ft->offset, ft->datatype, swap)) -
                         (is_absolute(time_spec.kind) ? msg.stamp : 0.0);
        cloud->time.push_back(std::isfinite(t) ? static_cast<float>(t) : 0.f);
      }
    }
  if (report) *report = {static_cast<std::size_t>(n), dropped, std::nullopt};
  return cloud;
}

GpsFix gps_fix_from(const NavSatFixMsg& msg) {
  GpsFix fix;
  fix.stamp = msg.stamp;
  fix.latitude = msg.latitude;
  fix.longitude = msg.longitude;
  fix.altitude = msg.altitude;
  switch (msg.status) {
    case -1: fix.status = GpsStatus::kNoFix; break;
    case 0: fix.status = GpsStatus::kSingle; break;
    case 1: case 2: fix.status = GpsStatus::kDifferential; break;  // SBAS, GBAS augmentation
    default: fix.status = GpsStatus::kInvalid; break;
  }
  if (msg.position_covariance_type == 0) {
    fix.covariance.setConstant(std::numeric_limits<double>::quiet_NaN());
  } else {
    for (int i = 0; i < 9; ++i) fix.covariance(i / 3, i % 3) = msg.position_covariance[static_cast<std::size_t>(i)];
  }
  return fix;
}

ImuSample imu_sample_from(const ImuMsg& msg) {
  ImuSample s;
  s.stamp = msg.stamp;
  s.angular_velocity = msg.angular_velocity;
  s.linear_acceleration = msg.linear_acceleration;
  if (msg.orientation_covariance0 != -1 && std::abs(msg.orientation.norm() - 1.0) < 1e-3)
    s.orientation = msg.orientation.normalized();
  return s;
}

std::optional<Eigen::Isometry3d> static_transform(const std::vector<StaticTransform>& transforms, const std::string& to,
                                                  const std::string& from) {
  // Breadth first from `to`: T_to_frame for every frame reached.
  std::map<std::string, Eigen::Isometry3d> reached{{to, Eigen::Isometry3d::Identity()}};
  std::deque<std::string> queue{to};
  while (!queue.empty()) {
    const std::string a = queue.front();
    queue.pop_front();
    if (a == from) return reached.at(a);
    for (const auto& t : transforms) {
      std::optional<std::pair<std::string, Eigen::Isometry3d>> next;
      if (t.parent == a) next.emplace(t.child, t.T);                 // T_a_child
      else if (t.child == a) next.emplace(t.parent, t.T.inverse());  // T_a_parent
      if (next && !reached.count(next->first)) {
        reached[next->first] = reached.at(a) * next->second;
        queue.push_back(next->first);
      }
    }
  }
  return std::nullopt;
}

}  // namespace artslam
