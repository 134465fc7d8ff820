#include "api/json_codec.hpp"

#include <cmath>
#include <stdexcept>

namespace artslam::api {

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

namespace {
double required_number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) throw std::invalid_argument(std::string("gps fix: missing field '") + key + "'");
  if (!j[key].is_number()) throw std::invalid_argument(std::string("gps fix: field '") + key + "' is not a number");
  return j[key].get<double>();
}
}  // namespace

nlohmann::json gps_fix_to_json(const GpsFix& fix) {
  nlohmann::json cov = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cov.push_back(fix.covariance(r, c));
  return {{"stamp", fix.stamp},         {"lat", fix.latitude},        {"lon", fix.longitude},
          {"alt", fix.altitude},        {"covariance_enu", cov},      {"status", std::string(to_string(fix.status))},
          {"satellites", fix.satellites}};
}

GpsFix gps_fix_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("gps fix: expected a JSON object");
  GpsFix fix;
  fix.stamp = required_number(j, "stamp");
  fix.latitude = required_number(j, "lat");
  fix.longitude = required_number(j, "lon");
  fix.altitude = required_number(j, "alt");
  if (j.contains("covariance_enu")) {
    const auto& cov = j["covariance_enu"];
    if (!cov.is_array() || cov.size() != 9)
      throw std::invalid_argument("gps fix: field 'covariance_enu' must hold 9 numbers");
    for (std::size_t i = 0; i < 9; ++i) {
      if (!cov[i].is_number()) throw std::invalid_argument("gps fix: 'covariance_enu' holds a non-number");
      fix.covariance(static_cast<int>(i / 3), static_cast<int>(i % 3)) = cov[i].get<double>();
    }
  }
  fix.status = GpsStatus::kSingle;
  if (j.contains("status")) {
    const std::string s = j["status"].is_string() ? j["status"].get<std::string>() : "";
    bool known = false;
    for (auto st : {GpsStatus::kInvalid, GpsStatus::kNoFix, GpsStatus::kSingle, GpsStatus::kDifferential,
                    GpsStatus::kRtkFloat, GpsStatus::kRtkFixed})
      if (to_string(st) == s) fix.status = st, known = true;
    if (!known) throw std::invalid_argument("gps fix: unknown status '" + s + "'");
  }
  if (j.contains("satellites") && j["satellites"].is_number_integer()) fix.satellites = j["satellites"].get<int>();
  return fix;
}

}  // namespace artslam::api
