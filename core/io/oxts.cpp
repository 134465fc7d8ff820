#include "core/io/oxts.hpp"

#include <cmath>

#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"

namespace artslam {

OxtsRecord parse_oxts_line(const std::string& line, const std::filesystem::path& file, std::size_t line_no) {
  const auto values = parse_numbers(line);
  if (!values) throw IoError(file, line_no, "OXTS packet holds a value that is not a number");
  if (values->size() < 30)
    throw IoError(file, line_no, "OXTS packet needs 30 values, found " + std::to_string(values->size()));
  const auto& v = *values;
  OxtsRecord r;
  double* fields[] = {&r.lat, &r.lon, &r.alt, &r.roll, &r.pitch, &r.yaw, &r.vn, &r.ve, &r.vf, &r.vl, &r.vu,
                      &r.ax,  &r.ay,  &r.az,  &r.af,   &r.al,    &r.au,  &r.wx, &r.wy, &r.wz, &r.wf, &r.wl,
                      &r.wu,  &r.pos_accuracy, &r.vel_accuracy};
  for (std::size_t i = 0; i < 25; ++i) *fields[i] = v[i];
  int* modes[] = {&r.navstat, &r.numsats, &r.posmode, &r.velmode, &r.orimode};
  static constexpr const char* kModeNames[] = {"navstat", "numsats", "posmode", "velmode", "orimode"};
  for (std::size_t i = 0; i < 5; ++i) {
    const double m = v[25 + i];
    if (!std::isfinite(m)) {
      *modes[i] = -1;  // unknown
      continue;
    }
    // Small codes and counts: beyond int, the cast itself would be undefined (found by tests/fuzz/fuzz_text_files).
    if (m < -1 || m > 1e6 || m != std::floor(m))
      throw IoError(file, line_no, std::string("OXTS ") + kModeNames[i] + " must be a whole number from -1 to 1e6");
    *modes[i] = static_cast<int>(m);
  }
  return r;
}

OxtsRecord read_oxts_file(const std::filesystem::path& file) {
  const auto lines = read_lines(file);
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (!is_blank(lines[i])) return parse_oxts_line(lines[i], file, i + 1);
  throw IoError(file, "empty OXTS file");
}

GpsStatus gps_status_from_posmode(int posmode) {
  switch (posmode) {
    case 0: case 1: case 10: case 11: return GpsStatus::kNoFix;  // none, search, no data, blanked
    case 2: case 3: case 12: case 13: case 20: case 21: return GpsStatus::kSingle;  // Doppler, SPS
    case 4: case 7: case 8: case 14: case 18: case 22: return GpsStatus::kDifferential;  // DGPS, SBAS, OmniSTAR
    case 5: case 9: case 15: case 17: case 23: return GpsStatus::kRtkFloat;  // RTK float, OmniSTAR HP/XP
    case 6: case 16: case 24: return GpsStatus::kRtkFixed;                  // RTK integer
    default: return GpsStatus::kInvalid;
  }
}

GpsFix gps_fix_from_oxts(const OxtsRecord& r, double stamp) {
  GpsFix fix;
  fix.stamp = stamp;
  fix.latitude = r.lat;
  fix.longitude = r.lon;
  fix.altitude = r.alt;
  fix.satellites = r.numsats;
  fix.status = gps_status_from_posmode(r.posmode);
  const bool finite = std::isfinite(r.lat) && std::isfinite(r.lon) && std::isfinite(r.alt);
  if (!finite) fix.status = GpsStatus::kInvalid;
  const double sigma = (std::isfinite(r.pos_accuracy) && r.pos_accuracy > 0) ? r.pos_accuracy : 10.0;
  fix.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 4 * sigma * sigma).asDiagonal();
  return fix;
}

ImuSample imu_sample_from_oxts(const OxtsRecord& r, double stamp) {
  ImuSample s;
  s.stamp = stamp;
  s.linear_acceleration = {r.ax, r.ay, r.az};
  s.angular_velocity = {r.wx, r.wy, r.wz};
  if (std::isfinite(r.roll) && std::isfinite(r.pitch) && std::isfinite(r.yaw))
    s.orientation = Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(r.pitch, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(r.roll, Eigen::Vector3d::UnitX());
  return s;
}

Trajectory lidar_poses_from_oxts(const std::vector<OxtsRecord>& records, const Eigen::Isometry3d& T_velo_imu) {
  Trajectory out;
  if (records.empty()) return out;
  constexpr double kEarthRadius = 6378137.0;  // the devkit's constant
  const double scale = std::cos(records.front().lat * M_PI / 180.0);
  auto imu_pose = [&](const OxtsRecord& r) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() << scale * r.lon * M_PI * kEarthRadius / 180.0,
        scale * kEarthRadius * std::log(std::tan((90.0 + r.lat) * M_PI / 360.0)), r.alt;
    pose.linear() = (Eigen::AngleAxisd(r.yaw, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(r.pitch, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(r.roll, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    return pose;
  };
  const Eigen::Isometry3d first_inv = imu_pose(records.front()).inverse();
  const Eigen::Isometry3d T_imu_velo = T_velo_imu.inverse();
  for (const auto& r : records) out.poses.push_back(T_velo_imu * (first_inv * imu_pose(r)) * T_imu_velo);
  return out;
}

}  // namespace artslam
