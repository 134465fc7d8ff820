#include "storage/session_dataset.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace artslam::storage {

namespace {

std::optional<std::uint64_t> count(const nlohmann::json& j, const char* key, const std::string& what) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  if (!j[key].is_number_unsigned() || j[key].get<std::uint64_t>() > kMaxDeclaredSamples)
    throw std::invalid_argument(what + ": field '" + key + "' must be a count from 0 to " +
                                std::to_string(kMaxDeclaredSamples));
  return j[key].get<std::uint64_t>();
}

}  // namespace

SessionDataset parse_session_dataset(std::string_view text, const std::string& what) {
  SessionDataset d;
  if (text.empty()) return d;
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument(what + " must be a JSON object");
  if (j.contains("T_lidar_imu") && !j["T_lidar_imu"].is_null()) {
    const auto& m = j["T_lidar_imu"];
    const std::string field = what + ": field 'T_lidar_imu'";
    if (!m.is_array() || m.size() != 16) throw std::invalid_argument(field + " must be 16 numbers, row-major");
    Eigen::Matrix4d T;
    for (std::size_t i = 0; i < 16; ++i) {
      if (!m[i].is_number() || !std::isfinite(m[i].get<double>()))
        throw std::invalid_argument(what + ": field 'T_lidar_imu[" + std::to_string(i) + "]' is not a finite number");
      T(static_cast<int>(i / 4), static_cast<int>(i % 4)) = m[i].get<double>();
    }
    if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      throw std::invalid_argument(field + ": the last row must be 0 0 0 1");
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0)
      throw std::invalid_argument(field + ": the rotation part is not a rotation (orthonormal, determinant +1)");
    if (T.topRightCorner<3, 1>().norm() > 1000)
      throw std::invalid_argument(field + ": the translation is over 1 km");
    d.T_lidar_imu.matrix() = T;
  }
  d.gps_fixes = count(j, "gps_fixes", what);
  d.imu_samples = count(j, "imu_samples", what);
  return d;
}

}  // namespace artslam::storage
