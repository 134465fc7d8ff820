#include "storage/sensor_repository.hpp"

#include <cmath>
#include <limits>

#include "storage/blob_codec.hpp"

namespace artslam::storage {

namespace {
[[noreturn]] void invalid(const char* what, std::size_t i, const char* why) {
  throw StoreError(std::string(what) + " " + std::to_string(i) + " of the batch: " + why, StoreErrc::kInvalid);
}
}  // namespace

std::size_t insert_gps(SqlConnection& db, SessionId session, std::span<const GpsFix> fixes) {
  auto q = db.cached(
      "INSERT INTO gps_fixes (session_id, stamp, latitude, longitude, altitude, covariance, status, satellites) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id, stamp) DO NOTHING");
  std::size_t added = 0;
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const GpsFix& f = fixes[i];
    if (!std::isfinite(f.stamp)) invalid("GPS fix", i, "the stamp is not finite");
    const Eigen::MatrixXd covariance = f.covariance;
    q->reset();
    q->bind(1, session).bind(2, f.stamp).bind(3, f.latitude).bind(4, f.longitude).bind(5, f.altitude);
    q->bind_blob(6, matrix_blob(covariance)).bind(7, static_cast<int>(f.status)).bind(8, f.satellites);
    q->run();
    added += static_cast<std::size_t>(db.changes());
  }
  return added;
}

std::vector<GpsFix> select_gps(SqlConnection& db, SessionId session, std::optional<double> after) {
  auto q = db.cached(
      "SELECT stamp, latitude, longitude, altitude, covariance, status, satellites FROM gps_fixes "
      "WHERE session_id = ? AND stamp > ? ORDER BY stamp");
  q->bind(1, session).bind(2, after.value_or(-std::numeric_limits<double>::infinity()));
  std::vector<GpsFix> out;
  while (q->step()) {
    GpsFix f;
    f.stamp = q->column_double(0);
    f.latitude = q->column_double(1);
    f.longitude = q->column_double(2);
    f.altitude = q->column_double(3);
    const Eigen::MatrixXd c = matrix_from_blob(q->column_blob_view(4), "GPS covariance");
    if (c.rows() != 3 || c.cols() != 3) throw StoreError("GPS covariance is not 3×3", StoreErrc::kBadFile);
    f.covariance = c;
    f.status = static_cast<GpsStatus>(q->column_int(5));
    f.satellites = static_cast<int>(q->column_int(6));
    out.push_back(f);
  }
  return out;
}

std::size_t insert_imu(SqlConnection& db, SessionId session, std::span<const ImuSample> samples) {
  auto q = db.cached(
      "INSERT INTO imu_samples (session_id, stamp, ax, ay, az, wx, wy, wz, qw, qx, qy, qz) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id, stamp) DO NOTHING");
  std::size_t added = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ImuSample& s = samples[i];
    if (!std::isfinite(s.stamp)) invalid("IMU sample", i, "the stamp is not finite");
    q->reset();
    q->bind(1, session).bind(2, s.stamp);
    for (int k = 0; k < 3; ++k) q->bind(3 + k, s.linear_acceleration[k]);
    for (int k = 0; k < 3; ++k) q->bind(6 + k, s.angular_velocity[k]);
    if (s.orientation)
      q->bind(9, s.orientation->w()).bind(10, s.orientation->x()).bind(11, s.orientation->y()).bind(12, s.orientation->z());
    q->run();
    added += static_cast<std::size_t>(db.changes());
  }
  return added;
}

std::vector<ImuSample> select_imu(SqlConnection& db, SessionId session, std::optional<double> after) {
  auto q = db.cached(
      "SELECT stamp, ax, ay, az, wx, wy, wz, qw, qx, qy, qz FROM imu_samples WHERE session_id = ? AND stamp > ? "
      "ORDER BY stamp");
  q->bind(1, session).bind(2, after.value_or(-std::numeric_limits<double>::infinity()));
  std::vector<ImuSample> out;
  while (q->step()) {
    ImuSample s;
    s.stamp = q->column_double(0);
    for (int k = 0; k < 3; ++k) s.linear_acceleration[k] = q->column_double(1 + k);
    for (int k = 0; k < 3; ++k) s.angular_velocity[k] = q->column_double(4 + k);
    if (!q->column_is_null(7))
      s.orientation = Eigen::Quaterniond(q->column_double(7), q->column_double(8), q->column_double(9), q->column_double(10));
    out.push_back(s);
  }
  return out;
}

}  // namespace artslam::storage
