#include "core/io/point_times.hpp"

#include <cmath>

namespace artslam {

std::string_view to_string(PointTimeField f) {
  switch (f) {
    case PointTimeField::kNone: return "none";
    case PointTimeField::kVelodyneTime: return "time (float32 s from the stamp, Velodyne)";
    case PointTimeField::kOusterT: return "t (uint32 ns from the stamp, Ouster)";
    case PointTimeField::kHesaiTimestamp: return "timestamp (float64 s, absolute, Hesai)";
    case PointTimeField::kLivoxOffsetTime: return "offset_time (uint32 ns from the stamp, Livox)";
  }
  return "unknown";
}

PointTimeSpec find_point_time_field(const std::vector<NamedField>& fields) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto& [name, type] = fields[i];
    if (name == "time" && type == 7) return {PointTimeField::kVelodyneTime, i};
    if (name == "t" && type == 6) return {PointTimeField::kOusterT, i};
    if (name == "timestamp" && type == 8) return {PointTimeField::kHesaiTimestamp, i};
    if (name == "offset_time" && type == 6) return {PointTimeField::kLivoxOffsetTime, i};
  }
  return {};
}

double point_time_seconds(PointTimeField kind, double value) {
  switch (kind) {
    case PointTimeField::kOusterT:
    case PointTimeField::kLivoxOffsetTime: return value * 1e-9;
    case PointTimeField::kVelodyneTime:
    case PointTimeField::kHesaiTimestamp: return value;
    case PointTimeField::kNone: break;
  }
  return 0;
}

void anchor_point_times(PointCloud& cloud, double origin, double stamp) {
  const double shift = origin - stamp;
  for (float& t : cloud.time) t = static_cast<float>(t + shift);
}

}  // namespace artslam
