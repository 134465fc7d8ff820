#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/filter/deskew.hpp"
#include "core/util/geometry.hpp"

using namespace artslam;

namespace {

// A sweep of `n` points around the sensor (2-60 m), timed from t0 to t1 by azimuth as a spinning head takes
// them; `unswept` holds where each point is in the frame at the stamp.
struct Sweep {
  PointCloud unswept;
  std::vector<double> time;
};

Sweep sweep(std::size_t n, double t0, double t1, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> range(2.0, 60.0), height(-2.0, 8.0);
  Sweep s;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(n);
    const double azimuth = M_PI - 2.0 * M_PI * u;
    const double r = range(rng);
    const double z = height(rng);
    s.unswept.points.emplace_back(static_cast<float>(r * std::cos(azimuth)), static_cast<float>(r * std::sin(azimuth)),
                                  static_cast<float>(z));
    s.unswept.intensity.push_back(static_cast<float>(u));
    s.time.push_back(t0 + (t1 - t0) * u);
  }
  return s;
}

// What the sensor measured: each point in the sensor frame at its own time, T(τ)⁻¹ p.
template <class PoseAt>
PointCloud measured(const Sweep& s, PoseAt pose_at_time) {
  PointCloud c;
  c.intensity = s.unswept.intensity;
  for (std::size_t i = 0; i < s.unswept.size(); ++i) {
    const Eigen::Isometry3d T = pose_at_time(s.time[i]);
    c.points.push_back((T.inverse() * s.unswept.points[i].cast<double>()).cast<float>());
    c.time.push_back(static_cast<float>(s.time[i]));
  }
  return c;
}

double max_error(const PointCloud& a, const PointCloud& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double((a.points[i] - b.points[i]).norm()));
  return worst;
}

Vector6d xi_velocity(const Eigen::Vector3d& v) {
  Vector6d xi = Vector6d::Zero();
  xi.tail<3>() = v;
  return xi;
}

Vector6d twist(double wx, double wy, double wz, double vx, double vy, double vz) {
  Vector6d xi;
  xi << wx, wy, wz, vx, vy, vz;
  return xi;
}

// Gyro samples every `period` s over [from, to] of the rate `rate(t)` (LiDAR frame), as an IMU mounted with
// X_lidar = R_lidar_imu X_imu reports it.
template <class Rate>
std::vector<ImuSample> gyro(double stamp, double from, double to, double period, const Eigen::Matrix3d& R_lidar_imu,
                            Rate rate) {
  std::vector<ImuSample> out;
  for (double t = from; t <= to + 1e-12; t += period) {
    ImuSample s;
    s.stamp = stamp + t;
    s.angular_velocity = R_lidar_imu.transpose() * rate(t);
    out.push_back(s);
  }
  return out;
}

}  // namespace

TEST(Deskew, ModeDecidesFromThePointTimes) {
  PointCloud c;
  c.points.assign(3, Eigen::Vector3f(1, 2, 3));
  EXPECT_FALSE(wants_deskew(c, DeskewMode::kAuto));  // no times
  EXPECT_FALSE(wants_deskew(c, DeskewMode::kOn));
  c.time.assign(3, 0.f);  // a converter's zeros (compensated scans)
  EXPECT_FALSE(wants_deskew(c, DeskewMode::kAuto));
  EXPECT_TRUE(wants_deskew(c, DeskewMode::kOn));
  c.time[1] = 0.05f;
  EXPECT_TRUE(wants_deskew(c, DeskewMode::kAuto));
  EXPECT_FALSE(wants_deskew(c, DeskewMode::kOff));
  EXPECT_EQ(time_span(c), std::make_pair(0.0, double(0.05f)));
}

// A sweep taken under a known constant twist (a turn at 15 m/s, some pitch and roll rate), its motion given as
// the previous scan's T_prev_curr: deskewing restores the unswept cloud within float precision, whichever time
// the stamp refers to (sweep start, middle, end).
TEST(Deskew, ConstantTwistRestoresTheUnsweptCloud) {
  const Vector6d xi = twist(0.02, -0.03, 0.6, 15.0, 0.4, -0.1);
  const double dt = 0.1;
  const Eigen::Isometry3d motion = se3_exp(dt * xi);  // T_prev_curr: the previous stamp dt ago
  for (const auto& [t0, t1] : {std::pair{0.0, 0.1}, std::pair{-0.05, 0.05}, std::pair{-0.1, 0.0}}) {
    const Sweep s = sweep(20000, t0, t1, 7);
    const PointCloud skewed = measured(s, [&](double t) { return se3_exp(t * xi); });
    ASSERT_GT(max_error(skewed, s.unswept), 1.0);  // a metre and more: worth undoing
    const PointCloud restored = deskew(skewed, constant_velocity_sweep(motion, dt));
    ASSERT_EQ(restored.size(), s.unswept.size());
    EXPECT_LT(max_error(restored, s.unswept), 2e-5) << "sweep " << t0 << " .. " << t1;  // 60 m in float: ~4e-6
    EXPECT_EQ(restored.intensity, skewed.intensity);
    EXPECT_FALSE(restored.has_time());  // every point is now as if taken at the stamp
  }
}

TEST(Deskew, SweepPoseFollowsTheTwistBothWaysFromTheStamp) {
  const Vector6d xi = twist(0.1, 0.0, -0.4, 8.0, 0.0, 0.2);
  const SweepMotion m = constant_velocity_sweep(se3_exp(0.1 * xi), 0.1);
  EXPECT_TRUE(pose_at(m, 0.0).isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(pose_at(m, -0.1).isApprox(se3_exp(-0.1 * xi), 1e-12));
  EXPECT_TRUE(pose_at(m, 0.07).isApprox(se3_exp(0.07 * xi), 1e-12));
  // No interval (the first scan): no motion.
  EXPECT_TRUE(pose_at(constant_velocity_sweep(se3_exp(0.1 * xi), 0.0), 0.05).isApprox(Eigen::Isometry3d::Identity()));
}

// The IMU variant with a constant rate: the gyro (in a frame turned against the LiDAR) gives the rotation, the
// velocity is constant in the sensor frame; the motion is then one constant twist and the result exact.
TEST(Deskew, ImuRotationAtAConstantRateIsExact) {
  const Eigen::Vector3d omega(0.05, -0.02, 0.8), velocity(12.0, -0.3, 0.05);
  Vector6d xi;
  xi << omega, velocity;
  const Eigen::Matrix3d R_lidar_imu =
      (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const double stamp = 100.0, t0 = -0.05, t1 = 0.05;
  const Sweep s = sweep(20000, t0, t1, 3);
  const PointCloud skewed = measured(s, [&](double t) { return se3_exp(t * xi); });
  // A 10 Hz INS (one sample per scan, as KITTI's OXTS) and a 200 Hz IMU.
  for (const double period : {0.1, 0.005}) {
    const auto imu = gyro(stamp, -0.1, 0.1, period, R_lidar_imu, [&](double) { return omega; });
    const SweepMotion m = sweep_motion(SweepTwist{xi_velocity(velocity), Vector6d::Zero()}, imu, stamp, t0, t1, R_lidar_imu);
    EXPECT_LT(max_error(deskew(skewed, m), s.unswept), 2e-5) << "IMU every " << period << " s";
  }
}

// A yaw rate that changes through the sweep (turning into a corner: 0.2 → 0.6 rad/s in 0.1 s), sampled at
// 200 Hz: the gyro follows it, constant velocity (the previous interval's mean rate, 0.1 rad/s) cannot.
TEST(Deskew, ImuRotationFollowsAChangingTurnRate) {
  const double stamp = 5.0, t0 = 0.0, t1 = 0.1;
  const Eigen::Vector3d velocity(15.0, 0.0, 0.0);
  const auto rate = [](double t) { return Eigen::Vector3d(0.0, 0.0, 0.2 + 4.0 * t); };
  // The true pose: the yaw angle integrates the rate exactly; the position integrates the heading (fine steps).
  const auto truth = [&](double t) {
    const double yaw = 0.2 * t + 2.0 * t * t;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    const int steps = 2000;
    for (int k = 0; k < steps; ++k) {
      const double s = (k + 0.5) * t / steps;
      p += Eigen::AngleAxisd(0.2 * s + 2.0 * s * s, Eigen::Vector3d::UnitZ()) * velocity * (t / steps);
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = p;
    return T;
  };
  const Sweep s = sweep(5000, t0, t1, 11);
  const PointCloud skewed = measured(s, truth);
  const auto imu = gyro(stamp, -0.05, 0.15, 0.005, Eigen::Matrix3d::Identity(), rate);
  const SweepMotion m =
      sweep_motion(SweepTwist{xi_velocity(velocity), Vector6d::Zero()}, imu, stamp, t0, t1, Eigen::Matrix3d::Identity());
  const double with_imu = max_error(deskew(skewed, m), s.unswept);
  // Constant velocity: the true motion over the previous 0.1 s, continued through this sweep.
  const Eigen::Isometry3d previous = truth(-0.1);
  const double constant = max_error(deskew(skewed, constant_velocity_sweep(previous.inverse(), 0.1)), s.unswept);
  EXPECT_LT(with_imu, 0.002);  // 60 m away: within 2 mm
  EXPECT_GT(constant, 20 * with_imu);
}

TEST(Deskew, SweepMotionUsesTheImuOnlyWhenItCoversTheSweep) {
  const Vector6d xi = twist(0.0, 0.0, 0.5, 10.0, 0.0, 0.0);
  const Eigen::Isometry3d motion = se3_exp(0.1 * xi);
  const auto still = [](double) { return Eigen::Vector3d::Zero(); };
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Covered: the gyro (no rotation) wins over constant velocity's 0.5 rad/s; the velocity stays.
  const auto covered = gyro(10.0, -0.1, 0.2, 0.1, I, still);
  const SweepMotion m = sweep_motion(constant_twist(motion, 0.1), covered, 10.0, 0.0, 0.1, I);
  EXPECT_NEAR(pose_at(m, 0.1).translation().x(), 1.0, 1e-9);
  EXPECT_NEAR(rotation_angle(pose_at(m, 0.1).linear()), 0.0, 1e-12);
  // Not covered (samples end before the sweep does, or begin after it starts): constant velocity.
  for (const auto& partial : {gyro(10.0, -0.1, 0.05, 0.05, I, still), gyro(10.0, 0.05, 0.2, 0.05, I, still),
                              std::vector<ImuSample>{}}) {
    const SweepMotion c = sweep_motion(constant_twist(motion, 0.1), partial, 10.0, 0.0, 0.1, I);
    EXPECT_TRUE(pose_at(c, 0.1).isApprox(motion, 1e-9));
  }
}

// Braking hard (-8 m/s² from 20 m/s) through the sweep: a twist that changes at the rate the tracker measured is
// followed to a fraction of a millimetre; constant velocity (the mean) is centimetres off at the ends.
TEST(Deskew, ChangingVelocityIsFollowed) {
  const double v0 = 20.0, a = -8.0, t0 = 0.0, t1 = 0.1;
  const auto truth = [&](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = v0 * t + 0.5 * a * t * t;
    return T;
  };
  const Sweep s = sweep(20000, t0, t1, 5);
  const PointCloud skewed = measured(s, truth);
  SweepTwist braking;
  braking.at_stamp(3) = v0;
  braking.change(3) = a;
  const double with_change = max_error(deskew(skewed, sweep_motion(braking, {}, 0.0, t0, t1, Eigen::Matrix3d::Identity())), s.unswept);
  const double constant = max_error(deskew(skewed, constant_velocity_sweep(truth(0.1), 0.1)), s.unswept);
  EXPECT_LT(with_change, 2e-4);
  EXPECT_GT(constant, 0.01);
}

// A turn that ends halfway between two poses (1 rad/s, then straight, always 12 m/s forward): with the gyro the
// velocity between them is forward only; a constant twist between them slides sideways.
TEST(Deskew, IntervalTwistFollowsTheGyroThroughTheEndOfATurn) {
  const double speed = 12.0, rate = 1.0, end_of_turn = 0.05;
  const auto yaw_rate = [&](double t) { return t < end_of_turn ? rate : 0.0; };
  const auto truth = [&](double t) {  // fine integration of the unicycle
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const int steps = 20000;
    double yaw = 0;
    for (int k = 0; k < steps; ++k) {
      const double h = t / steps, mid = (k + 0.5) * h;
      const double y = yaw + 0.5 * h * yaw_rate(mid);
      T.translation() += Eigen::Vector3d(std::cos(y), std::sin(y), 0.0) * speed * h;
      yaw += h * yaw_rate(mid);
    }
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
  };
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // 1 kHz gyro samples around the interval.
  const auto imu = gyro(0.0, -0.05, 0.15, 0.001, I, [&](double t) { return Eigen::Vector3d(0, 0, yaw_rate(t)); });
  const Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = truth(0.1);
  const Vector6d with_gyro = interval_twist(a, 0.0, b, 0.1, imu, I);
  const Vector6d constant = interval_twist(a, 0.0, b, 0.1, {}, I);
  EXPECT_NEAR(with_gyro(3), speed, 0.02);
  EXPECT_NEAR(with_gyro(4), 0.0, 0.02);
  EXPECT_GT(std::abs(constant(4)), 0.1);
  EXPECT_NEAR(with_gyro(2), 0.5 * rate, 0.01);  // the mean rate
}

// The accelerometer too: braking on a straight, then a steady turn, each seen by an IMU mounted off the LiDAR
// (lever arm, gravity in the specific force); the motion through the sweep is recovered from two poses before it.
TEST(Deskew, InertialSweepFollowsBrakingAndTurningFromAnOffsetImu) {
  const Eigen::Vector3d lever(-0.8, 0.3, -0.8);  // the IMU's origin in the LiDAR frame
  Eigen::Isometry3d T_lidar_imu = Eigen::Isometry3d::Identity();
  T_lidar_imu.translation() = lever;
  const double stamp = 50.0, t0 = 0.0, t1 = 0.1;
  // Braking at 8 m/s² from 20 m/s (at the stamp), level, along x.
  {
    const double v0 = 20.0, a = -8.0;
    const auto truth = [&](double t) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation().x() = v0 * t + 0.5 * a * t * t;
      return T;
    };
    std::vector<ImuSample> imu;
    for (double t = -0.2; t <= 0.2 + 1e-9; t += 0.005) {
      ImuSample s;
      s.stamp = stamp + t;
      s.linear_acceleration = Eigen::Vector3d(a, 0.0, 9.81);  // specific force: gravity pushes up
      s.orientation = Eigen::Quaterniond::Identity();
      imu.push_back(s);
    }
    const Sweep s = sweep(20000, t0, t1, 13);
    const PointCloud skewed = measured(s, truth);
    const auto m = inertial_sweep(truth(-0.15), stamp - 0.15, truth(-0.05), stamp - 0.05, imu, stamp, t0, t1, T_lidar_imu);
    ASSERT_TRUE(m.has_value());
    EXPECT_LT(max_error(deskew(skewed, *m), s.unswept), 1e-3);
  }
  // A steady left turn: 12 m/s at 1 rad/s; the IMU, off the turn's axis, feels its own centripetal force.
  {
    const Eigen::Vector3d omega(0, 0, 1.0), v(12.0, 0, 0);
    Vector6d xi;
    xi << omega, v;
    const Eigen::Vector3d u = v + omega.cross(lever);  // the IMU origin's velocity, constant in the moving frame
    std::vector<ImuSample> imu;
    for (double t = -0.2; t <= 0.2 + 1e-9; t += 0.005) {
      ImuSample s;
      s.stamp = stamp + t;
      s.angular_velocity = omega;
      s.linear_acceleration = omega.cross(u) + Eigen::Vector3d(0, 0, 9.81);
      s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0 * t, Eigen::Vector3d::UnitZ()));  // IMU to ENU
      imu.push_back(s);
    }
    const Sweep s = sweep(20000, t0, t1, 17);
    const PointCloud skewed = measured(s, [&](double t) { return se3_exp(t * xi); });
    const auto m = inertial_sweep(se3_exp(-0.15 * xi), stamp - 0.15, se3_exp(-0.05 * xi), stamp - 0.05, imu, stamp, t0,
                                  t1, T_lidar_imu);
    ASSERT_TRUE(m.has_value());
    EXPECT_LT(max_error(deskew(skewed, *m), s.unswept), 1e-3);
    // Without orientations (no gravity to take out) the accelerometer is not used.
    for (auto& sample : imu) sample.orientation.reset();
    EXPECT_FALSE(inertial_sweep(se3_exp(-0.15 * xi), stamp - 0.15, se3_exp(-0.05 * xi), stamp - 0.05, imu, stamp, t0,
                                t1, T_lidar_imu).has_value());
  }
}
