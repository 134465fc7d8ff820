#include "api/json_codec.hpp"

#include "core/types/sensor_checks.hpp"

#include <cmath>
#include <stdexcept>

#include "api/json_fields.hpp"

namespace artslam::api {

namespace jf = json_fields;

nlohmann::json error_body(const std::string& error, const std::string& detail) {
  return {{"error", error}, {"detail", detail}};
}

nlohmann::json pose_to_json(const Eigen::Isometry3d& pose) {
  nlohmann::json values = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) values.push_back(pose.matrix()(r, c));
  return values;
}

Eigen::Isometry3d pose_from_json(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 16) throw std::invalid_argument("pose: expected an array of 16 numbers");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number() || !std::isfinite(j[static_cast<std::size_t>(i)].get<double>()))
      throw std::invalid_argument("pose: element " + std::to_string(i) + " is not a finite number");
    m(i / 4, i % 4) = j[static_cast<std::size_t>(i)].get<double>();
  }
  Eigen::Isometry3d pose;
  pose.matrix() = m;
  return pose;
}

nlohmann::json gps_fix_to_json(const GpsFix& fix) {
  nlohmann::json cov = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cov.push_back(fix.covariance(r, c));
  return {{"stamp", fix.stamp},         {"lat", fix.latitude},        {"lon", fix.longitude},
          {"alt", fix.altitude},        {"covariance_enu", cov},      {"status", std::string(to_string(fix.status))},
          {"satellites", fix.satellites}};
}

GpsFix gps_fix_from_json(const nlohmann::json& j) {
  const std::string what = "gps fix";
  jf::require_object(j, what);
  GpsFix fix;
  fix.stamp = jf::number(j, "stamp", what);
  fix.latitude = jf::number(j, "lat", what);
  fix.longitude = jf::number(j, "lon", what);
  fix.altitude = jf::number(j, "alt", what);
  if (j.contains("covariance_enu")) {
    const auto cov = jf::numbers(j, "covariance_enu", 9, what);
    for (std::size_t i = 0; i < 9; ++i) fix.covariance(static_cast<int>(i / 3), static_cast<int>(i % 3)) = cov[i];
  }
  fix.status = GpsStatus::kSingle;
  if (const auto s = jf::optional_text(j, "status", what)) {
    bool known = false;
    for (auto st : {GpsStatus::kInvalid, GpsStatus::kNoFix, GpsStatus::kSingle, GpsStatus::kDifferential,
                    GpsStatus::kRtkFloat, GpsStatus::kRtkFixed})
      if (to_string(st) == *s) fix.status = st, known = true;
    if (!known) throw std::invalid_argument("gps fix: unknown status '" + *s + "'");
  }
  if (j.contains("satellites") && j["satellites"].is_number_integer()) fix.satellites = j["satellites"].get<int>();
  return fix;
}

nlohmann::json imu_sample_to_json(const ImuSample& s) {
  nlohmann::json j = {{"stamp", s.stamp},
                      {"acc", {s.linear_acceleration.x(), s.linear_acceleration.y(), s.linear_acceleration.z()}},
                      {"gyro", {s.angular_velocity.x(), s.angular_velocity.y(), s.angular_velocity.z()}}};
  if (s.orientation) j["orientation"] = {s.orientation->w(), s.orientation->x(), s.orientation->y(), s.orientation->z()};
  return j;
}

ImuSample imu_sample_from_json(const nlohmann::json& j) {
  const std::string what = "imu sample";
  jf::require_object(j, what);
  ImuSample s;
  s.stamp = jf::number(j, "stamp", what);
  const auto acc = jf::numbers(j, "acc", 3, what);
  const auto gyro = jf::numbers(j, "gyro", 3, what);
  s.linear_acceleration = {acc[0], acc[1], acc[2]};
  s.angular_velocity = {gyro[0], gyro[1], gyro[2]};
  if (j.contains("orientation") && !j["orientation"].is_null()) {
    const auto q = jf::numbers(j, "orientation", 4, what);
    const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1.0) > 1e-3)
      throw std::invalid_argument("imu sample: field 'orientation' is not a unit quaternion [w, x, y, z]");
    s.orientation = quat.normalized();
  }
  return s;
}

nlohmann::json geo_point_to_json(const GeoPoint& p) {
  return {{"latitude", p.latitude}, {"longitude", p.longitude}, {"altitude", p.altitude}};
}

GeoPoint geo_point_from_json(const nlohmann::json& j, const std::string& what) {
  jf::require_object(j, what);
  GeoPoint p;
  p.latitude = jf::number(j, "latitude", what);
  p.longitude = jf::number(j, "longitude", what);
  p.altitude = jf::optional_number(j, "altitude", what).value_or(0.0);
  if (const auto problem = geo_point_problem(p)) throw std::invalid_argument(what + ": " + *problem);
  return p;
}

}  // namespace artslam::api
