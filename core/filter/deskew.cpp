#include "core/filter/deskew.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

namespace artslam {

namespace {

// The piece of `motion` that holds τ: 0 before knots[0], k between knots[k-1] and knots[k].
std::size_t piece_of(const SweepMotion& motion, double tau) {
  return static_cast<std::size_t>(std::upper_bound(motion.knots.begin(), motion.knots.end(), tau) -
                                  motion.knots.begin());
}

// Each piece's pose at one known time of it (the stamp for the piece that holds it, else the knot nearer the
// stamp), integrated outwards from T(0) = I.
struct PieceStarts {
  std::vector<double> time;
  std::vector<Eigen::Isometry3d> pose;
};

PieceStarts piece_starts(const SweepMotion& motion) {
  const std::size_t pieces = motion.twists.size(), zero = piece_of(motion, 0.0);
  PieceStarts s{std::vector<double>(pieces, 0.0), std::vector<Eigen::Isometry3d>(pieces, Eigen::Isometry3d::Identity())};
  for (std::size_t k = zero + 1; k < pieces; ++k) {
    s.time[k] = motion.knots[k - 1];
    s.pose[k] = s.pose[k - 1] * se3_exp((s.time[k] - s.time[k - 1]) * motion.twists[k - 1]);
  }
  for (std::size_t k = zero; k-- > 0;) {
    s.time[k] = motion.knots[k];
    s.pose[k] = s.pose[k + 1] * se3_exp((s.time[k] - s.time[k + 1]) * motion.twists[k + 1]);
  }
  return s;
}

// The gyro's rate at absolute time t: linear between samples, held beyond the ends.
Eigen::Vector3d rate_at(const std::vector<ImuSample>& samples, double t) {
  if (t <= samples.front().stamp) return samples.front().angular_velocity;
  if (t >= samples.back().stamp) return samples.back().angular_velocity;
  const auto after = std::upper_bound(samples.begin(), samples.end(), t,
                                      [](double x, const ImuSample& s) { return x < s.stamp; });
  const ImuSample& a = *(after - 1);
  const ImuSample& b = *after;
  const double w = b.stamp > a.stamp ? (t - a.stamp) / (b.stamp - a.stamp) : 0.0;
  return (1.0 - w) * a.angular_velocity + w * b.angular_velocity;
}

}  // namespace

bool wants_deskew(const PointCloud& cloud, DeskewMode mode) {
  if (mode == DeskewMode::kOff || !cloud.has_time()) return false;
  if (mode == DeskewMode::kOn) return true;
  const auto [first, last] = time_span(cloud);
  return first < last;
}

std::pair<double, double> time_span(const PointCloud& cloud) {
  if (!cloud.has_time()) return {0.0, 0.0};
  const auto [lo, hi] = std::minmax_element(cloud.time.begin(), cloud.time.end());
  return {*lo, *hi};
}

SweepMotion constant_velocity_sweep(const Eigen::Isometry3d& motion, double dt) {
  // exp(dt ξ) = T_prev_curr: the pose at the previous stamp seen from this one is exp(-dt ξ).
  return SweepMotion{{}, {dt > 0 ? Vector6d(se3_log(motion) / dt) : Vector6d::Zero()}};
}

SweepMotion imu_sweep(const std::vector<ImuSample>& samples, double stamp, double t0, double t1,
                      const Eigen::Matrix3d& R_lidar_imu, const Eigen::Vector3d& velocity) {
  SweepMotion m;
  for (const ImuSample& s : samples)
    if (s.stamp - stamp > t0 && s.stamp - stamp < t1) m.knots.push_back(s.stamp - stamp);
  // Piece k spans [from, to] within the sweep; its rotation rate is the mean of the (linear) rate there.
  for (std::size_t k = 0; k <= m.knots.size(); ++k) {
    const double from = k == 0 ? t0 : m.knots[k - 1], to = k == m.knots.size() ? t1 : m.knots[k];
    const Eigen::Vector3d rate = 0.5 * (rate_at(samples, stamp + from) + rate_at(samples, stamp + to));
    Vector6d xi;
    xi << R_lidar_imu * rate, velocity;
    m.twists.push_back(xi);
  }
  return m;
}

SweepMotion sweep_motion(const Eigen::Isometry3d& motion, double dt, const std::vector<ImuSample>& imu, double stamp,
                         double t0, double t1, const Eigen::Matrix3d& R_lidar_imu) {
  SweepMotion constant = constant_velocity_sweep(motion, dt);
  const double reach = t1 - t0;
  const bool covered = !imu.empty() && imu.front().stamp <= stamp + t0 && imu.front().stamp >= stamp + t0 - reach &&
                       imu.back().stamp >= stamp + t1 && imu.back().stamp <= stamp + t1 + reach;
  if (!covered) return constant;
  return imu_sweep(imu, stamp, t0, t1, R_lidar_imu, constant.twists.front().tail<3>());
}

Eigen::Isometry3d pose_at(const SweepMotion& motion, double tau) {
  const PieceStarts starts = piece_starts(motion);
  const std::size_t k = piece_of(motion, tau);
  return starts.pose[k] * se3_exp((tau - starts.time[k]) * motion.twists[k]);
}

PointCloud deskew(const PointCloud& cloud, const SweepMotion& motion) {
  PointCloud out;
  out.points.resize(cloud.size());
  out.intensity = cloud.intensity;
  if (!cloud.has_time() || motion.twists.empty()) {
    out.points = cloud.points;
    return out;
  }
  const PieceStarts starts = piece_starts(motion);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const double tau = cloud.time[i];
      const std::size_t k = piece_of(motion, tau);
      const Eigen::Isometry3d T = starts.pose[k] * se3_exp((tau - starts.time[k]) * motion.twists[k]);
      out.points[i] = (T * cloud.points[i].cast<double>()).cast<float>();
    }
  });
  return out;
}

}  // namespace artslam
