#pragma once
#include <optional>
#include <string>

#include "core/geo/enu_frame.hpp"
#include "core/types/sensors.hpp"

// What makes a sensor record unusable, found where it enters (an upload, a file): each check returns what is
// wrong, naming the field, or nothing. A fix of latitude 91 or altitude 1e308 is not a bad measurement to
// screen later but garbage that would poison a map's origin, so it is refused outright.

namespace artslam {

// Documented ranges (docs/api.md, "Values").
inline constexpr double kMaxStamp = 4102444800.0;   // s: 2100-01-01 in Unix time; stamps are ≥ 0
inline constexpr double kMinAltitude = -11000.0;    // m: below the deepest trench
inline constexpr double kMaxAltitude = 100000.0;    // m: the edge of space
inline constexpr double kMaxAcceleration = 1000.0;  // m/s² per axis (100 g)
inline constexpr double kMaxAngularRate = 100.0;    // rad/s per axis

std::optional<std::string> stamp_problem(double stamp, const char* field = "stamp");
std::optional<std::string> geo_point_problem(const GeoPoint& p);
// Finite, symmetric and positive semi-definite, variances ≤ 1e12 m².
std::optional<std::string> covariance_problem(const Eigen::Matrix3d& c, const char* field = "covariance");
std::optional<std::string> gps_fix_problem(const GpsFix& fix);
std::optional<std::string> imu_sample_problem(const ImuSample& sample);

}  // namespace artslam
