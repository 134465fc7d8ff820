#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

namespace artslam {

// Quality of a GNSS position solution, ordered from worst to best so comparisons make sense.
enum class GpsStatus : std::uint8_t { kInvalid = 0, kNoFix, kSingle, kDifferential, kRtkFloat, kRtkFixed };

std::string_view to_string(GpsStatus status);

struct GpsFix {
  double stamp = 0.0;  // seconds
  double latitude = 0.0;   // degrees, WGS84
  double longitude = 0.0;  // degrees, WGS84
  double altitude = 0.0;   // metres above the ellipsoid (or as the receiver reports it)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // ENU, m²
  GpsStatus status = GpsStatus::kInvalid;
  int satellites = -1;  // -1: unknown
};

struct ImuSample {
  double stamp = 0.0;
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // m/s², IMU frame
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s, IMU frame
  std::optional<Eigen::Quaterniond> orientation;  // IMU frame -> local level (ENU), when the unit gives it
};

using GpsFixConstPtr = std::shared_ptr<const GpsFix>;
using ImuSampleConstPtr = std::shared_ptr<const ImuSample>;

}  // namespace artslam
