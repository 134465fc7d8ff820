#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/geo/enu_alignment.hpp"
#include "core/geo/gps_interpolation.hpp"
#include "core/geo/gps_screen.hpp"
#include "core/graph/pose_graph.hpp"
#include "core/pipeline/backend.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {

const GeoPoint kOrigin{49.0, 8.4, 110.0};

// A gently curving 300 m drive: one keyframe every 3 m, 10 scans/s, the true LiDAR poses in ENU.
struct Drive {
  std::vector<Eigen::Isometry3d> truth;  // T_enu_lidar
  std::vector<double> stamps;
};

Drive make_drive(int keyframes = 100) {
  Drive d;
  Eigen::Isometry3d pose = pose_xyz_yaw(0, 0, 0, 0.6);
  for (int i = 0; i < keyframes; ++i) {
    d.truth.push_back(pose);
    d.stamps.push_back(0.3 * i);
    pose = pose * pose_xyz_yaw(3.0, 0, 0, std::sin(i * 0.05) * 0.03);
  }
  return d;
}

// Odometry that turns 0.3° too far at every step: tens of metres off after 300 m.
std::vector<KeyframeConstPtr> drifting_keyframes(const Drive& d) {
  std::vector<KeyframeConstPtr> kfs;
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d drift = pose_xyz_yaw(0, 0, 0, 0.3 * M_PI / 180);
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    if (i > 0) odom = odom * (d.truth[i - 1].inverse() * d.truth[i]) * drift;
    auto kf = std::make_shared<Keyframe>();
    kf->id = i, kf->scan_seq = i, kf->stamp = d.stamps[i], kf->odom = odom;
    kf->cloud = std::make_shared<const PointCloud>();
    kfs.push_back(kf);
  }
  return kfs;
}

// Fixes at the antenna (lever arm in the LiDAR frame) at every keyframe stamp, with white noise.
std::vector<GpsFix> fixes_of(const Drive& d, const Eigen::Vector3d& lever, double sigma, std::uint32_t seed = 7) {
  const EnuFrame enu(kOrigin);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<GpsFix> fixes;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Vector3d p = d.truth[i] * lever + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const GeoPoint g = enu.to_geodetic(p);
    GpsFix f;
    f.stamp = d.stamps[i], f.latitude = g.latitude, f.longitude = g.longitude, f.altitude = g.altitude;
    f.covariance = Eigen::Matrix3d::Identity() * std::max(sigma * sigma, 1e-4);
    f.status = GpsStatus::kDifferential;
    fixes.push_back(f);
  }
  return fixes;
}

SlamConfig gps_config() {
  SlamConfig c;
  c.loop.enabled = false;  // the keyframes carry no clouds here
  c.graph.use_floor = false;
  return c;
}

Eigen::Isometry3d lidar_from_imu(const Eigen::Vector3d& lever) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = lever;
  return T;
}

// Positions of the optimised keyframes in the truth's ENU frame, minus the truth: RMSE.
double rmse_against_truth(const BackEnd& backend, const Drive& d) {
  const EnuFrame truth_frame(kOrigin);
  double sq = 0;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    const Eigen::Vector3d p = truth_frame.to_enu(backend.enu()->to_geodetic(backend.pose(i).translation()));
    sq += (p - d.truth[i].translation()).squaredNorm();
  }
  return std::sqrt(sq / static_cast<double>(d.truth.size()));
}

}  // namespace

TEST(GpsInterpolation, InterpolatesBetweenFixesAndRefusesGapsAndTheOutside) {
  std::vector<GpsFix> fixes(3);
  for (int i = 0; i < 3; ++i) fixes[i].stamp = i, fixes[i].latitude = 10 * i, fixes[i].status = GpsStatus::kRtkFixed;
  fixes[1].status = GpsStatus::kSingle;
  fixes[2].stamp = 5.0;
  const auto mid = interpolate_gps(fixes, 0.25, 2.0);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->latitude, 2.5, 1e-12);
  EXPECT_EQ(mid->status, GpsStatus::kSingle);  // the worse of the two
  EXPECT_NEAR(interpolate_gps(fixes, 1.0, 2.0)->latitude, 10.0, 1e-12);
  EXPECT_FALSE(interpolate_gps(fixes, 3.0, 2.0));   // between fixes 4 s apart
  EXPECT_TRUE(interpolate_gps(fixes, 3.0, 5.0));
  EXPECT_FALSE(interpolate_gps(fixes, -0.5, 2.0));  // before the first
  EXPECT_FALSE(interpolate_gps(fixes, 5.5, 2.0));   // after the last
  EXPECT_FALSE(interpolate_gps({}, 1.0, 2.0));
}

TEST(EnuAlignment, RecoversAKnownHeadingAndOffsetAndNeedsSpread) {
  const Eigen::Isometry3d T = pose_xyz_yaw(120.0, -40.0, 1.0, 2.1);
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 10; ++i) {
    src.emplace_back(3.0 * i, 0.2 * i * i, 0.05 * i);
    dst.push_back(T * src.back());
  }
  const auto est = align_yaw_translation(src, dst, 20.0);
  ASSERT_TRUE(est);
  EXPECT_TRUE(est->isApprox(T, 1e-9));
  src.resize(3), dst.resize(3);  // 6 m of travel: the heading would be noise
  EXPECT_FALSE(align_yaw_translation(src, dst, 20.0));
}

TEST(PoseGraph, OrientationPriorTurnsAFreeNodeToTheMeasuredRotation) {
  PoseGraph g;
  g.add_node(0, Eigen::Isometry3d::Identity());
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  g.add_orientation_prior(0, q, 0.01, 0.02);
  g.add_position_prior(0, Eigen::Vector3d(1, 2, 3), Eigen::Matrix3d::Identity());
  g.optimize(50);
  EXPECT_LT(Eigen::Quaterniond(g.pose(0).linear()).angularDistance(q), 1e-6);
  EXPECT_THROW(g.add_orientation_prior(0, q, 0.0, 1.0), std::invalid_argument);
}

TEST(PoseGraph, AGaussMarkovBiasAbsorbsASlowGpsWanderThatOdometryContradicts) {
  // Precise odometry along a straight line; the fixes wander 1 m sideways and back over the drive, as a
  // receiver's slowly drifting error does. Independent fixes bend the chain along; with a bias chain the
  // wander goes into the bias, and the chain stays straight.
  auto max_sideways = [](bool with_bias) {
    PoseGraph g;
    Matrix6d info = Matrix6d::Identity();
    info.diagonal() << 1e6, 1e6, 1e6, 2500, 2500, 2500;  // 0.001 rad, 0.02 m per step
    for (int i = 0; i < 40; ++i) {
      g.add_node(i, pose_xyz_yaw(2.0 * i, 0, 0, 0));
      if (i > 0) g.add_relative(i - 1, i, pose_xyz_yaw(2.0, 0, 0, 0), info);
      if (with_bias) {
        if (i == 0) g.add_bias(i, 2.0, 100.0);
        else g.add_bias(i, 2.0, 100.0, i - 1, 0.5);
      }
      const Eigen::Vector3d fix(2.0 * i, std::sin(2 * M_PI * i / 40.0), 0.0);
      g.add_position_prior(i, fix, Eigen::Matrix3d::Identity() * 0.0025, Eigen::Vector3d::Zero(),
                           RobustKernel::kNone, 1.0, with_bias ? std::optional<std::uint64_t>(i) : std::nullopt);
    }
    g.optimize(100);
    double worst = 0;
    for (int i = 0; i < 40; ++i) worst = std::max(worst, std::abs(g.pose(i).translation().y()));
    return worst;
  };
  EXPECT_GT(max_sideways(false), 0.7);
  EXPECT_LT(max_sideways(true), 0.2);
}

TEST(GpsBackEnd, PriorsPullADriftedTrajectoryOntoTheTruthAtTheLeverArm) {
  const Drive d = make_drive();
  const Eigen::Vector3d lever(-0.81, 0.32, -0.80);
  const auto kfs = drifting_keyframes(d);
  // The odometry alone, placed at the start, ends tens of metres away.
  const Eigen::Vector3d odometry_end = (d.truth.front() * kfs.back()->odom).translation();
  EXPECT_GT((odometry_end - d.truth.back().translation()).head<2>().norm(), 10.0);
  BackEnd backend(gps_config(), lidar_from_imu(lever), kOrigin);
  backend.add_gps(fixes_of(d, lever, 0.3));
  for (const auto& kf : kfs) backend.add(kf);
  backend.finish();
  EXPECT_TRUE(backend.gps_usage().aligned);
  EXPECT_EQ(backend.gps_usage().priors, kfs.size());
  EXPECT_LT(rmse_against_truth(backend, d), 0.3);

  // Without the lever arm the same fixes put every LiDAR position about a metre off.
  BackEnd wrong(gps_config(), Eigen::Isometry3d::Identity(), kOrigin);
  wrong.add_gps(fixes_of(d, lever, 0.3));
  for (const auto& kf : kfs) wrong.add(kf);
  wrong.finish();
  EXPECT_GT(rmse_against_truth(wrong, d), 0.7);
}

TEST(GpsBackEnd, FixesArrivingAfterTheKeyframesAreUsedToo) {
  const Drive d = make_drive(60);
  const auto kfs = drifting_keyframes(d);
  BackEnd backend(gps_config(), Eigen::Isometry3d::Identity(), kOrigin);
  for (const auto& kf : kfs) backend.add(kf);
  EXPECT_FALSE(backend.gps_usage().aligned);
  backend.add_gps(fixes_of(d, Eigen::Vector3d::Zero(), 0.2));
  backend.finish();
  EXPECT_EQ(backend.gps_usage().priors, kfs.size());
  EXPECT_LT(rmse_against_truth(backend, d), 0.3);
}

TEST(GpsBackEnd, BadFixesNeverBendTheMap) {
  const Drive d = make_drive();
  const auto kfs = drifting_keyframes(d);
  const auto clean = fixes_of(d, Eigen::Vector3d::Zero(), 0.2);
  auto run = [&](const std::vector<GpsFix>& fixes, GpsScreenStats* stats) {
    auto backend = std::make_unique<BackEnd>(gps_config(), Eigen::Isometry3d::Identity(), kOrigin);
    backend->add_gps(screen_gps(fixes, 100.0, stats));
    for (const auto& kf : kfs) backend->add(kf);
    backend->finish();
    return backend;
  };
  const auto reference = run(clean, nullptr);

  // Faults: NaN, (0, 0), no solution, a 400 m jump, and a 30 m outlier that screening lets through (it is
  // within the jump limit) but the robust kernel must hold off.
  auto faulty = clean;
  faulty[10].latitude = std::numeric_limits<double>::quiet_NaN();
  faulty[20].latitude = 0, faulty[20].longitude = 0;
  faulty[30].status = GpsStatus::kInvalid;
  const EnuFrame enu(kOrigin);
  auto shift = [&](GpsFix& f, const Eigen::Vector3d& by) {
    const GeoPoint g = enu.to_geodetic(enu.to_enu({f.latitude, f.longitude, f.altitude}) + by);
    f.latitude = g.latitude, f.longitude = g.longitude, f.altitude = g.altitude;
  };
  shift(faulty[40], {400, 0, 0});
  shift(faulty[60], {0, 30, 0});
  GpsScreenStats stats;
  const auto result = run(faulty, &stats);
  EXPECT_EQ(stats.nonfinite, 1u);
  EXPECT_EQ(stats.zero, 1u);
  EXPECT_EQ(stats.bad_status, 1u);
  EXPECT_GE(stats.jumps, 1u);
  double worst = 0;
  for (const auto& kf : kfs)
    worst = std::max(worst, (result->pose(kf->id).translation() - reference->pose(kf->id).translation()).norm());
  EXPECT_LT(worst, 0.25);
  EXPECT_LT(rmse_against_truth(*result, d), 0.3);
}

TEST(GpsBackEnd, AnInsOrientationAlignsAtTheFirstFix) {
  const Drive d = make_drive(30);
  const auto kfs = drifting_keyframes(d);
  std::vector<ImuSample> imu;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    ImuSample s;
    s.stamp = d.stamps[i];
    s.orientation = Eigen::Quaterniond(d.truth[i].linear());  // IMU = LiDAR frame here
    imu.push_back(s);
  }
  BackEnd backend(gps_config(), Eigen::Isometry3d::Identity(), kOrigin);
  backend.add_gps(fixes_of(d, Eigen::Vector3d::Zero(), 0.05));
  backend.add_imu(imu);
  backend.add(kfs[0]);
  EXPECT_TRUE(backend.gps_usage().aligned);
  for (std::size_t i = 1; i < kfs.size(); ++i) backend.add(kfs[i]);
  backend.finish();
  EXPECT_EQ(backend.gps_usage().imu_priors, kfs.size());
  EXPECT_LT(rmse_against_truth(backend, d), 0.15);
  auto heading_error = [&](const Eigen::Isometry3d& pose) {
    return Eigen::Quaterniond(pose.linear()).angularDistance(Eigen::Quaterniond(d.truth[29].linear()));
  };
  EXPECT_GT(heading_error(d.truth.front() * kfs[29]->odom), 0.15);  // the odometry alone: 9° off
  EXPECT_LT(heading_error(backend.pose(29)), 0.05);
}

TEST(GpsBackEnd, WithoutGpsTheMapStaysInTheFirstKeyframesFrame) {
  const Drive d = make_drive(20);
  const auto kfs = drifting_keyframes(d);
  BackEnd backend(gps_config());
  for (const auto& kf : kfs) backend.add(kf);
  backend.finish();
  EXPECT_FALSE(backend.enu());
  for (const auto& kf : kfs) EXPECT_TRUE(backend.pose(kf->id).isApprox(kf->odom, 1e-9));
}

// χ² per kind at known residuals: an odometry edge 0.1 m off at σ 0.05 m is χ² 4; a position prior 1 m off at
// σ 0.5 m is χ² 4, and 1 once its noise scale says its variance is four times what it stated.
TEST(PoseGraph, Chi2PerEdgeKindAndThePositionNoiseScale) {
  PoseGraph g;
  g.add_node(0, Eigen::Isometry3d::Identity());
  g.add_node(1, pose_xyz_yaw(1.1, 0, 0));
  g.set_fixed(0);
  Matrix6d info = Matrix6d::Identity() * 400;  // σ 0.05 everywhere
  g.add_relative(0, 1, pose_xyz_yaw(1.0, 0, 0), info);
  g.add_position_prior(1, Eigen::Vector3d(1.1, 1.0, 0), Eigen::Matrix3d::Identity() * 0.25);
  auto chi2 = g.chi2();
  ASSERT_EQ(chi2.size(), 2u);
  EXPECT_NEAR(chi2[EdgeKind::kOdometry].chi2, 4.0, 1e-9);
  EXPECT_EQ(chi2[EdgeKind::kOdometry].dof, 6u);
  EXPECT_NEAR(chi2[EdgeKind::kGps].chi2, 4.0, 1e-9);
  g.set_position_noise_scale(Eigen::Vector3d::Constant(4.0), Eigen::Vector3d::Ones());
  EXPECT_NEAR(g.chi2()[EdgeKind::kGps].chi2, 1.0, 1e-9);
  const auto residuals = g.position_residuals();
  ASSERT_EQ(residuals.size(), 1u);
  EXPECT_TRUE(residuals[0].error.isApprox(Eigen::Vector3d(0, 1.0, 0), 1e-12));
}

// An INS mounted 1.5° askew in heading of its calibration: with a mounting offset the graph finds the 1.5° and
// the chain keeps its GPS-given heading; without one, the orientation priors turn the chain.
TEST(PoseGraph, ARotationOffsetAbsorbsAnInsMountingError) {
  const double skew = 1.5 * M_PI / 180;
  const auto heading = [&](bool with_offset, Eigen::Vector3d* offset) {
    PoseGraph g;
    Matrix6d info = Matrix6d::Identity();
    info.diagonal() << 1e8, 1e8, 1e8, 1e4, 1e4, 1e4;
    std::optional<std::uint64_t> m;
    if (with_offset) m = g.add_rotation_offset(0.05);
    for (int i = 0; i < 30; ++i) {
      g.add_node(i, pose_xyz_yaw(3.0 * i, 0, 0, 0));
      if (i > 0) g.add_relative(i - 1, i, pose_xyz_yaw(3.0, 0, 0, 0), info);
      g.add_position_prior(i, Eigen::Vector3d(3.0 * i, 0, 0), Eigen::Matrix3d::Identity() * 0.04);
      g.add_orientation_prior(i, Eigen::Quaterniond(Eigen::AngleAxisd(skew, Eigen::Vector3d::UnitZ())), 0.0005,
                              0.0017, RobustKernel::kNone, 1.0, m);
    }
    g.optimize(100);
    if (offset) *offset = g.rotation_offset(*m);
    return Eigen::AngleAxisd(g.pose(15).linear()).angle();
  };
  Eigen::Vector3d offset;
  EXPECT_LT(heading(true, &offset), 0.05 * M_PI / 180);
  EXPECT_NEAR(offset.z(), skew, 0.05 * M_PI / 180);
  EXPECT_GT(heading(false, nullptr), 0.5 * M_PI / 180);
}

// A GPS that states 1 m but errs 3 m (slow, as a receiver's error wanders): the back end finds the slow part's
// variance several times what the model allows and the precise odometry keeps the trajectory's shape.
TEST(GpsBackEnd, AnOverconfidentGpsIsFoundOutAndDownWeighted) {
  const Drive d = make_drive(150);
  const Eigen::Vector3d lever(-0.81, 0.32, -0.80);
  std::vector<KeyframeConstPtr> kfs;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    auto kf = std::make_shared<Keyframe>();
    kf->id = i, kf->scan_seq = i, kf->stamp = d.stamps[i], kf->odom = d.truth[0].inverse() * d.truth[i];
    Matrix6d info = Matrix6d::Zero();
    info.diagonal() << 1e8, 1e8, 1e8, 4e4, 4e4, 4e4;  // good odometry: 1e-4 rad, 5 mm per keyframe
    kf->odom_information = info;
    kf->cloud = std::make_shared<const PointCloud>();
    kfs.push_back(kf);
  }
  auto fixes = fixes_of(d, lever, 0.0);
  const EnuFrame enu(kOrigin);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    // 3 m of slowly varying error, 1 m stated.
    const double t = static_cast<double>(i) / static_cast<double>(fixes.size());
    const Eigen::Vector3d error(3.0 * std::sin(2 * M_PI * t), 3.0 * std::cos(3 * M_PI * t), 4.0 * std::sin(3 * M_PI * t + 0.5));
    const Eigen::Vector3d p = enu.to_enu({fixes[i].latitude, fixes[i].longitude, fixes[i].altitude}) + error;
    const GeoPoint g = enu.to_geodetic(p);
    fixes[i].latitude = g.latitude, fixes[i].longitude = g.longitude, fixes[i].altitude = g.altitude;
    fixes[i].covariance = Eigen::Vector3d(1, 1, 1).asDiagonal();
  }
  const auto run = [&](bool estimate) {
    SlamConfig c = gps_config();
    c.graph.use_imu = false;
    c.graph.gps_bias_stddev = 0.5;  // both components: the white one and the bias chain's
    c.graph.gps_estimate_noise = estimate;
    auto backend = std::make_shared<BackEnd>(c, lidar_from_imu(lever));
    backend->add_gps(fixes);
    for (const auto& kf : kfs) backend->add(kf);
    backend->finish();
    return backend;
  };
  const auto estimated = run(true), trusted = run(false);
  // Horizontal and vertical, the model is found too confident (in its white or its slow part, wherever the fit
  // puts the error).
  const GpsUsage& u = estimated->gps_usage();
  std::printf("white scale %.2f %.2f, bias scale %.2f %.2f (horizontal, vertical)\n", u.noise_scale.x(), u.noise_scale.z(),
              u.bias_noise_scale.x(), u.bias_noise_scale.z());
  EXPECT_GT(std::max(u.noise_scale.x(), u.bias_noise_scale.x()), 4.0);
  EXPECT_GT(std::max(u.noise_scale.z(), u.bias_noise_scale.z()), 4.0);
  EXPECT_EQ(trusted->gps_usage().noise_scale, Eigen::Vector3d::Ones());
  EXPECT_EQ(trusted->gps_usage().bias_noise_scale, Eigen::Vector3d::Ones());
  // The shape: relative poses between keyframes 30 apart against the truth.
  const auto bend = [&](const BackEnd& b) {
    double worst = 0;
    for (std::size_t i = 30; i < d.truth.size(); ++i) {
      const Eigen::Isometry3d est = b.pose(i - 30).inverse() * b.pose(i);
      const Eigen::Isometry3d tru = d.truth[i - 30].inverse() * d.truth[i];
      worst = std::max(worst, (est.inverse() * tru).translation().norm());
    }
    return worst;
  };
  EXPECT_LT(bend(*estimated), 0.5 * bend(*trusted));
  const auto chi2 = estimated->chi2();
  std::printf("bend: estimated %.3f m, trusted %.3f m; chi2/dof gps %.2f, bias %.2f\n", bend(*estimated), bend(*trusted),
              chi2.at(EdgeKind::kGps).per_dof(), chi2.at(EdgeKind::kGpsBias).per_dof());
  EXPECT_LT(chi2.at(EdgeKind::kGpsBias).per_dof(), 3.0);  // consistent once re-weighted
}
