#include "core/io/bag_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/io/io_error.hpp"

namespace artslam {

std::string ros1_type_name(const std::string& type) {
  const auto at = type.find("/msg/");
  return at == std::string::npos ? type : type.substr(0, at) + type.substr(at + 4);
}

std::string choose_topic(const std::filesystem::path& file, const std::map<std::string, std::string>& types,
                         const std::string& type, const std::string& wanted, const char* flag, bool required) {
  std::vector<std::string> candidates;
  for (const auto& [topic, t] : types)
    if (t == type) candidates.push_back(topic);
  if (!wanted.empty()) {
    const auto it = types.find(wanted);
    if (it == types.end()) throw IoError(file, "no topic '" + wanted + "' in the bag (" + flag + ")");
    if (it->second != type) throw IoError(file, "topic '" + wanted + "' holds " + it->second + ", not " + type);
    return wanted;
  }
  if (candidates.size() == 1) return candidates.front();
  if (candidates.empty()) {
    if (required) throw IoError(file, std::string("no ") + type + " topic in the bag");
    return {};
  }
  std::string list;
  for (const auto& c : candidates) list += " " + c;
  throw IoError(file, std::to_string(candidates.size()) + " " + type + " topics (" + list.substr(1) + "): name one with " + flag);
}

std::string describe_fields(const PointCloud2Msg& cloud) {
  static const char* kTypes[] = {"?", "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  std::string s;
  for (const auto& f : cloud.fields) s += (s.empty() ? "" : " ") + f.name + ":" + kTypes[f.datatype <= 8 ? f.datatype : 0];
  if (const auto t = point_time_field(cloud.fields).kind; t != PointTimeField::kNone)
    s += "; per-point time: " + std::string(to_string(t));
  return s + "; frame " + cloud.frame_id;
}

std::vector<std::size_t> order_by_stamp(Dataset& d, const std::vector<double>& stamps,
                                        const std::function<std::string(std::size_t)>& name) {
  std::vector<std::size_t> order(stamps.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return stamps[a] < stamps[b]; });
  d.stamps.clear();
  for (const auto i : order) d.stamps.push_back(stamps[i]);
  for (std::size_t i = 1; i < d.stamps.size(); ++i)
    if (d.stamps[i] == d.stamps[i - 1]) d.warnings.push_back(name(order[i]) + " repeats the stamp before it");
  return order;
}

namespace {

// Drops what is not finite (a receiver without a fix writes NaN positions), saying how many and from where.
template <class T, class Finite>
void drop_non_finite(Dataset& d, std::vector<T>& items, const char* used_as, const char* what, Finite finite) {
  const auto first = std::find_if(items.begin(), items.end(), [&](const T& x) { return !finite(x); });
  if (first == items.end()) return;
  const double stamp = first->stamp;
  const auto n = items.size();
  items.erase(std::remove_if(items.begin(), items.end(), [&](const T& x) { return !finite(x); }), items.end());
  std::string topic;
  for (const auto& s : d.streams)
    if (s.used_as == used_as) topic = s.topic;
  d.warnings.push_back(d.root.string() + ": " + topic + ": " + std::to_string(n - items.size()) + " " + what +
                       " not finite, dropped (the first at stamp " + std::to_string(stamp) + ")");
}

}  // namespace

void finish_bag_dataset(Dataset& d, const std::string& lidar_frame, const std::string& imu_frame,
                        const std::string& gps_frame, const std::vector<StaticTransform>& transforms) {
  drop_non_finite(d, d.gps, "gps", "fixes with a position", [](const GpsFix& f) {
    return std::isfinite(f.latitude) && std::isfinite(f.longitude) && std::isfinite(f.altitude) && std::isfinite(f.stamp);
  });
  drop_non_finite(d, d.imu, "imu", "samples with a rate or acceleration", [](const ImuSample& s) {
    return s.angular_velocity.allFinite() && s.linear_acceleration.allFinite() && std::isfinite(s.stamp);
  });
  const auto by_stamp = [](const auto& a, const auto& b) { return a.stamp < b.stamp; };
  std::stable_sort(d.gps.begin(), d.gps.end(), by_stamp);
  std::stable_sort(d.imu.begin(), d.imu.end(), by_stamp);
  for (const auto& t : transforms) d.static_frames.push_back(t.parent + " -> " + t.child);
  const std::string unit = !imu_frame.empty() ? imu_frame : gps_frame;
  if (unit.empty() || d.gps.empty()) return;
  if (unit == lidar_frame) d.T_lidar_imu = Eigen::Isometry3d::Identity();
  else if (const auto T = static_transform(transforms, lidar_frame, unit)) d.T_lidar_imu = *T;
  else
    d.warnings.push_back(d.root.string() + ": no /tf_static path from '" + unit + "' to the LiDAR frame '" + lidar_frame +
                         "'; GPS/IMU lever arm unknown");
}

}  // namespace artslam
