#include "tools/sim/gps_model.hpp"

#include <cmath>
#include <random>

namespace artslam::sim {

Eigen::Isometry3d lidar_from_imu(const SimConfig& config) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = config.imu_in_lidar;
  return T;
}

GpsTrack simulate_gps(const std::vector<Eigen::Isometry3d>& lidar_poses, const std::vector<double>& times,
                      const SimConfig& config, const EnuFrame& frame) {
  const std::size_t n = lidar_poses.size();
  std::mt19937_64 rng(config.seed * 0x51AF3D2BULL + 99);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Isometry3d T_lidar_imu = lidar_from_imu(config);
  std::vector<Eigen::Isometry3d> imu(n);
  for (std::size_t i = 0; i < n; ++i) imu[i] = lidar_poses[i] * T_lidar_imu;

  // One outage, a tenth of the drive, after its middle.
  const std::size_t out_begin = config.gps_outage ? n * 55 / 100 : n, out_end = config.gps_outage ? n * 65 / 100 : n;

  // A 3-vector of draws, the vertical one scaled. Drawn z, y, x in that order, one statement each: the order
  // of a constructor's arguments is the compiler's choice (gcc, which made the drives simulated so far, took
  // them right to left; clang left to right), so only explicit statements give every build the same drive.
  const auto draw = [&] {
    const double z = config.gps_vertical_factor * gauss(rng);
    const double y = gauss(rng);
    const double x = gauss(rng);
    return Eigen::Vector3d(x, y, z);
  };
  GpsTrack track;
  Eigen::Vector3d bias = draw();
  bias *= config.gps_bias_sigma;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    const double dt = b > a ? times[b] - times[a] : 1.0;
    if (i > 0) {
      const double phi = std::exp(-(times[i] - times[i - 1]) / config.gps_bias_tau);
      const double q = std::sqrt(1 - phi * phi) * config.gps_bias_sigma;
      bias = phi * bias + q * draw();
    }
    const bool degraded = i >= out_begin && i < out_end;
    const double white = degraded ? config.outage_sigma : config.gps_white_sigma;
    Eigen::Vector3d error = bias + white * draw();
    if (degraded) error += Eigen::Vector3d(0.5, -0.3, 0.8) * config.outage_sigma;  // multipath pulls one way

    const Eigen::Vector3d p = imu[i].translation();
    const GeoPoint g = frame.to_geodetic(p + error);
    const Eigen::Matrix3d R = imu[i].linear();
    OxtsRecord r;
    r.lat = g.latitude, r.lon = g.longitude, r.alt = g.altitude;
    // R = Rz(yaw)·Ry(pitch)·Rx(roll), the devkit's convention; small noise as an RT3003 reports it.
    const double deg = M_PI / 180.0;
    r.yaw = std::atan2(R(1, 0), R(0, 0)) + 0.08 * deg * gauss(rng);
    r.pitch = std::asin(-std::clamp(R(2, 0), -1.0, 1.0)) + 0.02 * deg * gauss(rng);
    r.roll = std::atan2(R(2, 1), R(2, 2)) + 0.02 * deg * gauss(rng);
    const Eigen::Vector3d v = (imu[b].translation() - imu[a].translation()) / dt;
    r.ve = v.x(), r.vn = v.y(), r.vu = v.z();
    const Eigen::Vector3d v_body = R.transpose() * v;
    r.vf = v_body.x(), r.vl = v_body.y();
    // Specific force in the body frame: what the accelerometers read, gravity included.
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    if (i > 0 && i + 1 < n) {
      const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
      acc = 2.0 * ((imu[i + 1].translation() - p) / h1 - (p - imu[i - 1].translation()) / h0) / (h0 + h1);
    }
    const Eigen::Vector3d f_world = acc + Eigen::Vector3d(0, 0, 9.81);
    const Eigen::Vector3d f_body = R.transpose() * f_world;
    r.ax = f_body.x(), r.ay = f_body.y(), r.az = f_body.z();
    r.af = f_body.x(), r.al = f_body.y(), r.au = f_world.z();
    const Eigen::AngleAxisd rel(imu[a].linear().transpose() * imu[b].linear());
    const Eigen::Vector3d w = rel.axis() * rel.angle() / dt;
    r.wx = r.wf = w.x(), r.wy = r.wl = w.y(), r.wz = r.wu = w.z();
    const double sigma = degraded                      ? 1.2 * config.outage_sigma
                         : config.gps_stated_sigma > 0 ? config.gps_stated_sigma
                                                       : std::hypot(config.gps_white_sigma, config.gps_bias_sigma);
    r.pos_accuracy = sigma;
    r.vel_accuracy = degraded ? 0.3 : 0.03;
    r.navstat = 4;
    r.numsats = degraded ? 4 : 8 + static_cast<int>(i / 50 % 5);
    r.posmode = degraded ? 3 : 4;  // single point during the outage, differential otherwise
    r.velmode = r.posmode;
    r.orimode = 0;
    track.records.push_back(r);
    track.error_enu.push_back(error);
    track.degraded.push_back(degraded);
  }
  return track;
}

}  // namespace artslam::sim
