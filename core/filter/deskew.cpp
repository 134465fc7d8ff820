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

// The gyro's pieces over [from, to]: each sample time inside starts a new one; each piece's rate (LiDAR frame)
// is the mean of the linear rate over it.
struct GyroPiece {
  double from, to;
  Eigen::Vector3d rate;
};

std::vector<GyroPiece> gyro_pieces(const std::vector<ImuSample>& imu, double from, double to,
                                   const Eigen::Matrix3d& R_lidar_imu, std::vector<double> extra_knots = {}) {
  for (const ImuSample& s : imu)
    if (s.stamp > from && s.stamp < to) extra_knots.push_back(s.stamp);
  std::sort(extra_knots.begin(), extra_knots.end());
  extra_knots.erase(std::unique(extra_knots.begin(), extra_knots.end()), extra_knots.end());
  std::vector<GyroPiece> pieces;
  double start = from;
  for (std::size_t k = 0; k <= extra_knots.size(); ++k) {
    const double end = k == extra_knots.size() ? to : extra_knots[k];
    const Eigen::Vector3d rate =
        imu.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(0.5 * (rate_at(imu, start) + rate_at(imu, end)));
    pieces.push_back({start, end, R_lidar_imu * rate});
    start = end;
  }
  return pieces;
}

}  // namespace

bool imu_covers(const std::vector<ImuSample>& imu, double from, double to) {
  const double reach = to - from;
  bool before = false, after = false;
  for (const ImuSample& s : imu) {
    before = before || (s.stamp <= from && s.stamp >= from - reach);
    after = after || (s.stamp >= to && s.stamp <= to + reach);
  }
  return before && after;
}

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

SweepTwist constant_twist(const Eigen::Isometry3d& motion, double dt) {
  // exp(dt ξ) = T_prev_curr: the pose at the previous stamp seen from this one is exp(-dt ξ).
  return SweepTwist{dt > 0 ? Vector6d(se3_log(motion) / dt) : Vector6d::Zero(), Vector6d::Zero()};
}

SweepMotion constant_velocity_sweep(const Eigen::Isometry3d& motion, double dt) {
  return SweepMotion{{}, {constant_twist(motion, dt).at_stamp}};
}

SweepMotion sweep_motion(const SweepTwist& twist, const std::vector<ImuSample>& imu, double stamp, double t0,
                         double t1, const Eigen::Matrix3d& R_lidar_imu) {
  const bool gyro = imu_covers(imu, stamp + t0, stamp + t1);
  const bool changing = !twist.change.isZero();
  if (!gyro && !changing) return SweepMotion{{}, {twist.at_stamp}};
  // A twist changing linearly, taken constant over 1/16 of the sweep: at 10 m/s² over a 0.1 s sweep the position
  // is off by a·h²/8 < 0.2 mm.
  constexpr int kPieces = 16;
  std::vector<double> knots;
  if (changing)
    for (int k = 1; k < kPieces; ++k) knots.push_back(stamp + t0 + (t1 - t0) * k / kPieces);
  SweepMotion m;
  for (const GyroPiece& p : gyro_pieces(gyro ? imu : std::vector<ImuSample>{}, stamp + t0, stamp + t1, R_lidar_imu, knots)) {
    if (p.from > stamp + t0) m.knots.push_back(p.from - stamp);
    Vector6d xi = twist.at_stamp + (0.5 * (p.from + p.to) - stamp) * twist.change;
    if (gyro) xi.head<3>() = p.rate;
    m.twists.push_back(xi);
  }
  return m;
}

Vector6d interval_twist(const Eigen::Isometry3d& a, double from, const Eigen::Isometry3d& b, double to,
                        const std::vector<ImuSample>& imu, const Eigen::Matrix3d& R_lidar_imu) {
  const Eigen::Isometry3d relative = a.inverse() * b;
  Vector6d xi = se3_log(relative) / (to - from);
  if (!imu_covers(imu, from, to)) return xi;
  // The translation is ∫R(t) v dt, R(t) the gyro's rotation since `from`; over a piece of constant rate ω and
  // length h, ∫exp(ωs) ds = V(ωh)·h, which se3_exp gives as the translation of [ωh, h·e_i].
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), integral = Eigen::Matrix3d::Zero();
  for (const GyroPiece& p : gyro_pieces(imu, from, to, R_lidar_imu)) {
    const double h = p.to - p.from;
    Eigen::Matrix3d V;
    for (int i = 0; i < 3; ++i) {
      Vector6d unit = Vector6d::Zero();
      unit.head<3>() = p.rate * h;
      unit(3 + i) = h;
      V.col(i) = se3_exp(unit).translation();
    }
    integral += R * V;
    R = R * so3_exp(p.rate * h);
  }
  xi.tail<3>() = integral.colPivHouseholderQr().solve(relative.translation());
  return xi;
}

namespace {

// The IMU sample at time t: rate and specific force linear between samples, orientation interpolated (slerp).
struct Inertial {
  Eigen::Vector3d rate, force;
  Eigen::Quaterniond orientation;
};

Inertial inertial_at(const std::vector<ImuSample>& imu, double t) {
  const auto after = std::upper_bound(imu.begin(), imu.end(), t, [](double x, const ImuSample& s) { return x < s.stamp; });
  const ImuSample& a = after == imu.begin() ? *after : *(after - 1);
  const ImuSample& b = after == imu.end() ? imu.back() : *after;
  const double w = b.stamp > a.stamp ? std::clamp((t - a.stamp) / (b.stamp - a.stamp), 0.0, 1.0) : 0.0;
  return {(1 - w) * a.angular_velocity + w * b.angular_velocity, (1 - w) * a.linear_acceleration + w * b.linear_acceleration,
          a.orientation->slerp(w, *b.orientation)};
}

}  // namespace

std::optional<SweepMotion> inertial_sweep(const Eigen::Isometry3d& a, double from, const Eigen::Isometry3d& b,
                                          double to, const std::vector<ImuSample>& imu, double stamp, double t0,
                                          double t1, const Eigen::Isometry3d& T_lidar_imu) {
  const double start = std::min(from, stamp + t0), stop = std::max(to, stamp + t1);
  if (!(to > from) || !imu_covers(imu, start, stop)) return std::nullopt;
  // The accelerometer helps where it resolves the sweep: a speed change inside it. An INS reporting once a scan
  // (KITTI's OXTS) does not (measured: worse than the velocity's change between sweeps).
  int inside = 0;
  for (const ImuSample& s : imu) {
    if (!s.orientation) return std::nullopt;
    inside += s.stamp > stamp + t0 && s.stamp < stamp + t1;
  }
  if (inside < 2) return std::nullopt;
  const Eigen::Matrix3d R_li = T_lidar_imu.linear();
  const Eigen::Vector3d lever = T_lidar_imu.translation();  // the IMU's origin in the LiDAR frame
  const Eigen::Vector3d gravity(0.0, 0.0, -9.81);            // ENU, as the orientation's frame
  // The LiDAR-frame rate and the IMU origin's acceleration (LiDAR axes) at t.
  const auto motion_at = [&](double t) {
    const Inertial s = inertial_at(imu, t);
    return std::pair{Eigen::Vector3d(R_li * s.rate), Eigen::Vector3d(R_li * (s.force + s.orientation.inverse() * gravity))};
  };
  // Nodes: the samples, the interval's and the sweep's ends, and steps of at most 1/32 of the sweep between.
  std::vector<double> nodes{start, from, to, stamp + t0, stop};
  for (const ImuSample& s : imu)
    if (s.stamp > start && s.stamp < stop) nodes.push_back(s.stamp);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  const double step = std::max(t1 - t0, 1e-3) / 32;
  std::vector<double> grid{nodes.front()};
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    const int n = std::max(1, static_cast<int>(std::ceil((nodes[k] - nodes[k - 1]) / step)));
    for (int j = 1; j <= n; ++j) grid.push_back(nodes[k - 1] + (nodes[k] - nodes[k - 1]) * j / n);
  }
  // The IMU origin's velocity u (LiDAR axes, moving frame) is R(t)ᵀu0 + w(t), with w' = a - ω × w from w = 0
  // (midpoint steps), R the gyro's rotation since the first node.
  std::vector<Eigen::Matrix3d> R(grid.size(), Eigen::Matrix3d::Identity());
  std::vector<Eigen::Vector3d> w(grid.size(), Eigen::Vector3d::Zero()), rate(grid.size());
  rate[0] = motion_at(grid[0]).first;
  for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
    const double h = grid[k + 1] - grid[k];
    const auto [w0, a0] = motion_at(grid[k]);
    const auto [wm, am] = motion_at(grid[k] + 0.5 * h);
    const Eigen::Vector3d half = w[k] + 0.5 * h * (a0 - w0.cross(w[k]));
    w[k + 1] = w[k] + h * (am - wm.cross(half));
    R[k + 1] = R[k] * so3_exp(wm * h);
    rate[k + 1] = motion_at(grid[k + 1]).first;
  }
  // The LiDAR's translation from `from` to `to` in the frame at `from`, R(from)ᵀ ∫R (Rᵀu0 + w - ω × lever) dt
  // = R(from)ᵀ ((to - from) u0 + ∫R (w - ω × lever)): fixes u0.
  const std::size_t at_from = static_cast<std::size_t>(std::find(grid.begin(), grid.end(), from) - grid.begin());
  Eigen::Vector3d known = Eigen::Vector3d::Zero();
  for (std::size_t k = at_from; k + 1 < grid.size() && grid[k + 1] <= to; ++k) {
    const auto f = [&](std::size_t i) { return Eigen::Vector3d(R[i] * (w[i] - rate[i].cross(lever))); };
    known += 0.5 * (grid[k + 1] - grid[k]) * (f(k) + f(k + 1));
  }
  const Eigen::Vector3d u0 = (R[at_from] * (a.inverse() * b).translation() - known) / (to - from);
  const auto lidar_velocity = [&](std::size_t i) {
    return Eigen::Vector3d(R[i].transpose() * u0 + w[i] - rate[i].cross(lever));
  };
  SweepMotion m;
  for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
    if (grid[k + 1] <= stamp + t0 || grid[k] >= stamp + t1) continue;
    if (!m.twists.empty()) m.knots.push_back(grid[k] - stamp);
    Vector6d xi;
    xi << so3_log(R[k].transpose() * R[k + 1]) / (grid[k + 1] - grid[k]), 0.5 * (lidar_velocity(k) + lidar_velocity(k + 1));
    m.twists.push_back(xi);
  }
  if (m.twists.empty()) return std::nullopt;
  return m;
}

Eigen::Isometry3d pose_at(const SweepMotion& motion, double tau) {
  const PieceStarts starts = piece_starts(motion);
  const std::size_t k = piece_of(motion, tau);
  return starts.pose[k] * se3_exp((tau - starts.time[k]) * motion.twists[k]);
}

PointCloud deskew(const PointCloud& cloud, const SweepMotion& motion, std::vector<Eigen::Matrix3d>* rotations) {
  PointCloud out;
  out.points.resize(cloud.size());
  out.intensity = cloud.intensity;
  if (rotations) rotations->assign(cloud.size(), Eigen::Matrix3d::Identity());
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
      if (rotations) (*rotations)[i] = T.linear();
    }
  });
  return out;
}

}  // namespace artslam
