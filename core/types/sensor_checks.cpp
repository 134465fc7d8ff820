#include "core/types/sensor_checks.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

namespace artslam {

namespace {

std::string number(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::optional<std::string> vector_problem(const Eigen::Vector3d& v, const char* field, double limit, const char* unit) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) return std::string(field) + "[" + std::to_string(i) + "] is not a finite number";
    if (std::abs(v[i]) > limit)
      return std::string(field) + "[" + std::to_string(i) + "] " + number(v[i]) + " is beyond ±" + number(limit) + " " + unit;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> stamp_problem(double stamp, const char* field) {
  if (!std::isfinite(stamp)) return std::string(field) + " is not a finite number";
  if (stamp < 0 || stamp > kMaxStamp)
    return std::string(field) + " " + number(stamp) + " is outside [0, " + number(kMaxStamp) + "] s";
  return std::nullopt;
}

std::optional<std::string> geo_point_problem(const GeoPoint& p) {
  if (!std::isfinite(p.latitude) || std::abs(p.latitude) > 90)
    return "latitude " + number(p.latitude) + " is not within ±90°";
  if (!std::isfinite(p.longitude) || std::abs(p.longitude) > 180)
    return "longitude " + number(p.longitude) + " is not within ±180°";
  if (!std::isfinite(p.altitude) || p.altitude < kMinAltitude || p.altitude > kMaxAltitude)
    return "altitude " + number(p.altitude) + " is not within [" + number(kMinAltitude) + ", " + number(kMaxAltitude) + "] m";
  return std::nullopt;
}

std::optional<std::string> covariance_problem(const Eigen::Matrix3d& c, const char* field) {
  const std::string f(field);
  if (!c.allFinite()) return f + " holds a number that is not finite";
  if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, c.cwiseAbs().maxCoeff()))
    return f + " is not symmetric";
  if (c.diagonal().maxCoeff() > 1e12) return f + " has a variance above 1e12 m²";
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c, Eigen::EigenvaluesOnly).eigenvalues()[0];
  if (smallest < -1e-9 * std::max(1.0, c.diagonal().maxCoeff())) return f + " is not positive semi-definite";
  return std::nullopt;
}

std::optional<std::string> gps_fix_problem(const GpsFix& fix) {
  if (auto p = stamp_problem(fix.stamp)) return p;
  if (auto p = geo_point_problem({fix.latitude, fix.longitude, fix.altitude})) return p;
  if (auto p = covariance_problem(fix.covariance)) return p;
  if (fix.satellites < -1) return "satellites " + std::to_string(fix.satellites) + " is below 0 (-1: unknown)";
  if (static_cast<int>(fix.status) > static_cast<int>(GpsStatus::kRtkFixed)) return "status is not a known fix status";
  return std::nullopt;
}

std::optional<std::string> imu_sample_problem(const ImuSample& s) {
  if (auto p = stamp_problem(s.stamp)) return p;
  if (auto p = vector_problem(s.linear_acceleration, "linear_acceleration", kMaxAcceleration, "m/s²")) return p;
  if (auto p = vector_problem(s.angular_velocity, "angular_velocity", kMaxAngularRate, "rad/s")) return p;
  if (s.orientation) {
    const double n = s.orientation->coeffs().norm();
    if (!s.orientation->coeffs().allFinite() || std::abs(n - 1.0) > 1e-3)
      return "orientation is not a unit quaternion (norm " + number(n) + ")";
  }
  return std::nullopt;
}

}  // namespace artslam
