#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "eval_helpers.hpp"

#include <cmath>
#include <limits>
#include <random>

#include "core/filter/vertical_correction.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/dataset.hpp"
#include "core/pipeline/frontend.hpp"
#include "core/pipeline/offline_run.hpp"
#include "temp_dir.hpp"
#include "core/tracking/keyframe_rules.hpp"
#include "core/tracking/pretracker.hpp"
#include "core/tracking/tracker.hpp"
#include "core/registration/lie.hpp"
#include "core/util/geometry.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {


// A structured scene in the world frame: ground, walls of two streets, boxes and poles.
std::vector<Eigen::Vector3d> world_scene(std::mt19937& rng) {
  std::vector<Eigen::Vector3d> pts;
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 12000; ++i) pts.emplace_back(40 * u(rng), 40 * u(rng), -1.7);  // ground
  for (int i = 0; i < 8000; ++i) {
    const double x = 40 * u(rng), z = -1.7 + 4 * (u(rng) + 1);
    pts.emplace_back(x, 9.0 + 0.3 * std::sin(x), z), pts.emplace_back(x, -9.0, z);  // street walls
    pts.emplace_back(20.0 + std::cos(z), 40 * u(rng), z);                          // a cross wall
  }
  for (int b = 0; b < 12; ++b) {  // boxes and poles give the along-street direction
    const Eigen::Vector3d c(-35 + 6 * b, (b % 2 ? 6.0 : -6.0), -1.7);
    for (int i = 0; i < 600; ++i) pts.push_back(c + Eigen::Vector3d(0.6 * u(rng), 0.6 * u(rng), 1.5 * (u(rng) + 1)));
  }
  return pts;
}

// The scene as seen from `sensor` (world pose), within range, with 1 cm noise.
PointCloudConstPtr observe(const std::vector<Eigen::Vector3d>& world, const Eigen::Isometry3d& sensor,
                           std::mt19937& rng) {
  std::normal_distribution<double> noise(0, 0.01);
  auto cloud = std::make_shared<PointCloud>();
  const Eigen::Isometry3d inv = sensor.inverse();
  for (const auto& p : world) {
    const Eigen::Vector3d q = inv * p;
    if (q.norm() < 30 && q.norm() > 1) {
      cloud->points.push_back((q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).cast<float>());
      cloud->intensity.push_back(0.5f);
    }
  }
  return cloud;
}

Scan make_scan(std::uint64_t seq, PointCloudConstPtr cloud) { return Scan{seq, 0.1 * static_cast<double>(seq), cloud}; }

// The frames a front end with `config` gives for `scans` in `mode` (sequential: stepped after each scan).
std::vector<FramePose> front_end_frames(const SlamConfig& config, ExecutionMode mode,
                                        const std::vector<ScanConstPtr>& scans) {
  Executor executor(mode);
  FrontEnd fe(config, executor);
  std::vector<FramePose> frames;
  std::mutex m;
  auto sub = fe.frames.subscribe([&](const FramePoseConstPtr& f) {
    std::lock_guard lock(m);
    frames.push_back(*f);
  });
  for (const auto& s : scans) {
    fe.push(s);
    if (mode == ExecutionMode::kSequential) executor.run_until_idle();
  }
  executor.drain();
  return frames;
}

}  // namespace

TEST(KeyframeRules, FireExactlyAtTheThresholds) {
  TrackerConfig c;  // 5 m, 0.25 rad, 1 s
  EXPECT_FALSE(keyframe_due(c, pose_xyz_yaw(4.999, 0, 0, 0), 0.5));
  EXPECT_TRUE(keyframe_due(c, pose_xyz_yaw(3.0, 4.0, 0, 0), 0.5));  // |t| = 5 exactly
  EXPECT_FALSE(keyframe_due(c, pose_xyz_yaw(0, 0, 0, 0.2499), 0.5));
  EXPECT_TRUE(keyframe_due(c, pose_xyz_yaw(0, 0, 0, 0.25), 0.5));
  // The angle is the rotation angle about any axis, not acos(q.w) (half the angle).
  Eigen::Isometry3d tilted = Eigen::Isometry3d::Identity();
  tilted.linear() = Eigen::AngleAxisd(0.26, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  EXPECT_TRUE(keyframe_due(c, tilted, 0.5));
  EXPECT_FALSE(keyframe_due(c, Eigen::Isometry3d::Identity(), 0.999));
  EXPECT_TRUE(keyframe_due(c, Eigen::Isometry3d::Identity(), 1.0));
}

TEST(Tracker, FollowsAKnownMotionAndMakesKeyframesByTheRules) {
  std::mt19937 rng(3);
  const auto world = world_scene(rng);
  TrackerConfig tc;
  tc.skip_non_keyframes = false;
  RegistrationConfig rc;
  Tracker tracker(tc, rc);
  // 1.2 m and 0.02 rad per scan: keyframes every 5 m (the 5th scan) or 1 s, whichever first.
  std::size_t keyframes = 0;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  for (std::uint64_t i = 0; i < 20; ++i) {
    if (i > 0) truth = truth * pose_xyz_yaw(1.2, 0, 0, 0.02);
    const auto out = tracker.track(make_scan(i, observe(world, truth, rng)), std::nullopt, false);
    ASSERT_FALSE(out.frame.degraded) << i << " " << out.frame.degraded_reason;
    EXPECT_LT((out.frame.pose.translation() - truth.translation()).norm(), 0.05 + 0.005 * i) << i;
    EXPECT_LT(rotation_angle(out.frame.pose.linear().transpose() * truth.linear()), 0.005) << i;
    if (out.keyframe) {
      ++keyframes;
      EXPECT_EQ(out.keyframe->scan_seq, i);
      EXPECT_TRUE(out.frame.keyframe);
    }
  }
  // Keyframes at scans 0, 5, 10, 15 (5 m is reached at the fifth 1.2 m step... 4.8 m at 4, 6.0 at 5).
  EXPECT_EQ(keyframes, 4u);
}

TEST(Tracker, DegenerateScansNeverBreakTheRunNorWriteNaN) {
  std::mt19937 rng(5);
  const auto world = world_scene(rng);
  Tracker tracker(TrackerConfig{}, RegistrationConfig{});
  auto empty = std::make_shared<PointCloud>();
  auto few = std::make_shared<PointCloud>();
  for (int i = 0; i < 5; ++i) few->points.emplace_back(1.f * i, 2.f, 0.f), few->intensity.push_back(0.f);
  auto same = std::make_shared<PointCloud>();
  for (int i = 0; i < 500; ++i) same->points.emplace_back(3.f, 3.f, 3.f), same->intensity.push_back(0.f);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<PointCloudConstPtr> sequence;
  sequence.push_back(empty);  // no first keyframe possible yet
  for (int i = 0; i < 4; ++i) sequence.push_back(nullptr);  // placeholders: real scans
  sequence.push_back(few);
  sequence.push_back(same);
  sequence.push_back(empty);
  for (int i = 0; i < 4; ++i) sequence.push_back(nullptr);
  std::size_t degraded = 0;
  Eigen::Isometry3d first_real = Eigen::Isometry3d::Identity();  // scan 1 is the first keyframe: identity
  for (std::uint64_t i = 0; i < sequence.size(); ++i) {
    truth = truth * pose_xyz_yaw(0.8, 0, 0, 0);
    if (i == 1) first_real = truth;
    auto cloud = sequence[i] ? sequence[i] : observe(world, truth, rng);
    // A wild external guess on one scan: the tracker must not follow it.
    std::optional<Eigen::Isometry3d> guess;
    if (i == 10) guess = pose_xyz_yaw(80, -40, 5, 2.0);
    if (i == 11) guess = Eigen::Isometry3d(Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN()));
    const auto out = tracker.track(make_scan(i, cloud), guess, false);
    ASSERT_TRUE(is_finite(out.frame.pose)) << i;
    degraded += out.frame.degraded;
    if (sequence[i]) {
      EXPECT_TRUE(out.frame.degraded) << i;
    }
  }
  EXPECT_GE(degraded, 4u);
  // The wild and the NaN guesses were ignored: the track is still where the vehicle is.
  truth = truth * pose_xyz_yaw(0.8, 0, 0, 0);
  const auto last = tracker.track(make_scan(sequence.size(), observe(world, truth, rng)), std::nullopt, false);
  EXPECT_LT((last.frame.pose.translation() - (first_real.inverse() * truth).translation()).norm(), 1.0);
}

TEST(Tracker, CorridorWithoutFeaturesAlongItIsMarkedDegradedAndFollowsTheMotion) {
  // Two smooth parallel walls and a floor: nothing fixes the position along the corridor (x).
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> corridor;
  for (int i = 0; i < 30000; ++i) {
    const double x = 200 * u(rng);
    corridor.emplace_back(x, 2.5 * u(rng), -1.7);
    corridor.emplace_back(x, 2.5, -1.7 + 1.5 * (u(rng) + 1));
    corridor.emplace_back(x, -2.5, -1.7 + 1.5 * (u(rng) + 1));
  }
  TrackerConfig tc;
  tc.skip_non_keyframes = false;
  Tracker tracker(tc, RegistrationConfig{});
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::size_t degraded = 0;
  for (std::uint64_t i = 0; i < 12; ++i) {
    if (i > 0) truth = truth * pose_xyz_yaw(1.0, 0, 0, 0);
    // The odometry guess says 1 m per scan: along the corridor the tracker can only follow it.
    const auto out = tracker.track(make_scan(i, observe(corridor, truth, rng)),
                                   i > 0 ? std::optional(pose_xyz_yaw(1.0, 0, 0, 0)) : std::nullopt, false);
    ASSERT_TRUE(is_finite(out.frame.pose)) << i;
    if (i > 0) {
      EXPECT_TRUE(out.frame.degraded) << i;
      EXPECT_THAT(out.frame.degraded_reason, ::testing::HasSubstr("degenerate")) << i;
    }
    degraded += out.frame.degraded;
    EXPECT_LT((out.frame.pose.translation() - truth.translation()).norm(), 0.1) << i;
  }
  EXPECT_EQ(degraded, 11u);
}

TEST(FrontEnd, ThreadedAndSequentialAgreeAndSequentialIsBitIdentical) {
  std::mt19937 rng(9);
  const auto world = world_scene(rng);
  std::vector<ScanConstPtr> scans;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  for (std::uint64_t i = 0; i < 25; ++i) {
    if (i > 0) truth = truth * pose_xyz_yaw(0.9, 0.05, 0, 0.01);
    scans.push_back(std::make_shared<const Scan>(make_scan(i, observe(world, truth, rng))));
  }
  auto run = [&](ExecutionMode mode) {
    SlamConfig config;
    config.floor.sensor_height = 1.7;
    return front_end_frames(config, mode, scans);
  };
  const auto a = run(ExecutionMode::kSequential), b = run(ExecutionMode::kSequential);
  const auto c = run(ExecutionMode::kThreaded);
  ASSERT_EQ(a.size(), scans.size());
  ASSERT_EQ(c.size(), scans.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seq, i);
    EXPECT_EQ(c[i].seq, i);  // in scan order, threaded too
    EXPECT_TRUE(a[i].pose.matrix() == b[i].pose.matrix()) << i;
    EXPECT_LT((a[i].pose.translation() - c[i].pose.translation()).norm(), 1e-3) << i;
  }
  EXPECT_LT((a.back().pose.translation() - truth.translation()).norm(), 0.3);
}

// Scans whose points carry times, taken from a sensor moving at 12 m/s and turning (a sweep stamped at its start):
// the front end deskews them; sequential runs stay bit-identical and threaded ones agree, and the track is
// better than with deskew off.
TEST(FrontEnd, DeskewsTimedScansBitIdenticallyAndBetterThanWithout) {
  std::mt19937 rng(9);
  const auto world = world_scene(rng);
  Vector6d xi;
  xi << 0.0, 0.0, 0.08, 12.0, 0.0, 0.0;  // rad/s, m/s
  const double period = 0.1;
  std::vector<ScanConstPtr> scans;
  std::vector<Eigen::Isometry3d> truth;
  for (std::uint64_t i = 0; i < 20; ++i) {
    truth.push_back(se3_exp(static_cast<double>(i) * period * xi));
    // Each point at the time the head faced it (backwards at the stamp, clockwise), seen from where the sensor
    // was then.
    const PointCloudConstPtr still = observe(world, truth.back(), rng);
    auto swept = std::make_shared<PointCloud>();
    for (std::size_t k = 0; k < still->size(); ++k) {
      const Eigen::Vector3d q = still->points[k].cast<double>();
      const double azimuth = std::atan2(q.y(), q.x());  // (-π, π]; π at the start of the sweep
      const double tau = period * (M_PI - azimuth) / (2 * M_PI);
      swept->points.push_back((se3_exp(tau * xi).inverse() * q).cast<float>());
      swept->intensity.push_back(still->intensity[k]);
      swept->time.push_back(static_cast<float>(tau));
    }
    scans.push_back(std::make_shared<const Scan>(make_scan(i, swept)));
  }
  auto run = [&](ExecutionMode mode, DeskewMode deskew) {
    SlamConfig config;
    config.floor.enabled = false;
    config.prefilter.deskew = deskew;
    return front_end_frames(config, mode, scans);
  };
  const auto a = run(ExecutionMode::kSequential, DeskewMode::kAuto), b = run(ExecutionMode::kSequential, DeskewMode::kAuto);
  const auto c = run(ExecutionMode::kThreaded, DeskewMode::kAuto);
  const auto skewed = run(ExecutionMode::kSequential, DeskewMode::kOff);
  ASSERT_EQ(a.size(), scans.size());
  ASSERT_EQ(c.size(), scans.size());
  double deskewed_error = 0, skewed_error = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(a[i].pose.matrix() == b[i].pose.matrix()) << i;
    EXPECT_LT((a[i].pose.translation() - c[i].pose.translation()).norm(), 1e-3) << i;
    deskewed_error = std::max(deskewed_error, (a[i].pose.translation() - truth[i].translation()).norm());
    skewed_error = std::max(skewed_error, (skewed[i].pose.translation() - truth[i].translation()).norm());
  }
  EXPECT_LT(deskewed_error, 0.01);  // measured 3 mm; skewed 5 cm
  EXPECT_GT(skewed_error, 4 * deskewed_error);
}

TEST(FrontEnd, RefusesAGapInTheScans) {
  Executor executor(ExecutionMode::kSequential);
  FrontEnd fe(SlamConfig{}, executor);
  auto cloud = std::make_shared<const PointCloud>();
  fe.push(std::make_shared<const Scan>(Scan{4, 0.4, cloud}));
  EXPECT_THROW(fe.push(std::make_shared<const Scan>(Scan{6, 0.6, cloud})), std::invalid_argument);
  executor.drain();
}

TEST(VerticalCorrection, TurnsPointsUpAboutTheirHorizontalAxis) {
  PointCloud c;
  c.points = {{10, 0, 0}, {0, -20, -1}, {0, 0, 5}};
  const auto out = correct_vertical_angle(c, 0.5);
  const double e0 = std::atan2(out->points[0].z(), std::hypot(out->points[0].x(), out->points[0].y()));
  EXPECT_NEAR(e0 * 180 / M_PI, 0.5, 1e-5);
  const double e1_before = std::atan2(-1.0, 20.0);
  const double e1 = std::atan2(out->points[1].z(), std::hypot(out->points[1].x(), out->points[1].y()));
  EXPECT_NEAR((e1 - e1_before) * 180 / M_PI, 0.5, 1e-4);
  EXPECT_NEAR(out->points[1].norm(), c.points[1].norm(), 1e-4);                // ranges kept
  EXPECT_NEAR(std::atan2(out->points[1].y(), out->points[1].x()), -M_PI / 2, 1e-6);  // azimuth kept
  EXPECT_EQ(out->points[2], c.points[2]);
}

TEST(Tracker, WithATrustedGuessScansThatCannotBecomeKeyframesAreSkipped) {
  std::mt19937 rng(17);
  const auto world = world_scene(rng);
  TrackerConfig tc;
  tc.skip_non_keyframes = true;
  Tracker tracker(tc, RegistrationConfig{});
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<bool> matched, keyframe;
  for (std::uint64_t i = 0; i < 12; ++i) {
    const Eigen::Isometry3d step = pose_xyz_yaw(1.2, 0, 0, 0.0);
    if (i > 0) truth = truth * step;
    const auto out = tracker.track(make_scan(i, observe(world, truth, rng)), i > 0 ? std::optional(step) : std::nullopt,
                                   true);
    matched.push_back(out.frame.matched);
    keyframe.push_back(out.frame.keyframe);
    EXPECT_LT((out.frame.pose.translation() - truth.translation()).norm(), 0.1) << i;
  }
  // 1.2 m a scan: the guess says 6 m (a keyframe) at scans 5 and 10; only those are matched.
  for (std::size_t i = 1; i < 12; ++i) {
    EXPECT_EQ(matched[i], i == 5 || i == 10) << i;
    EXPECT_EQ(keyframe[i], i == 5 || i == 10) << i;
  }
}

TEST(OfflineRun, AnUnreadableScanIsReportedAndTheRunGoesOn) {
  artslam::test::TempDir dir;
  std::mt19937 rng(23);
  const auto world = world_scene(rng);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    if (i > 0) truth = truth * pose_xyz_yaw(0.8, 0, 0, 0);
    write_pcd(dir / ("scan" + std::to_string(i) + ".pcd"), *observe(world, truth, rng), PcdEncoding::kBinary);
  }
  std::filesystem::resize_file(dir / "scan3.pcd", 500);  // truncated upload
  const Dataset dataset = open_dataset(dir.path());
  SlamConfig config;
  config.run.threaded = false;
  config.floor.enabled = false;
  const OfflineRun run = run_offline(dataset, config);
  ASSERT_EQ(run.frames.size(), 6u);
  ASSERT_EQ(run.unreadable.size(), 1u);
  EXPECT_EQ(run.unreadable[0].first, 3u);
  EXPECT_NE(run.unreadable[0].second.find("scan3.pcd"), std::string::npos);
  EXPECT_TRUE(run.frames[3].degraded);
  for (const auto& f : run.frames) EXPECT_TRUE(is_finite(f.pose));
  EXPECT_LT((run.frames[5].pose.translation() - truth.translation()).norm(), 0.3);
}

TEST(PreTracker, TruncatedCostCountsUnpairedPointsAtTheReach) {
  RegistrationResult r;
  r.fitness = 0.04;  // m², over the pairs
  r.correspondences = 50;
  // Half the 100 source points paired at 0.04 m², half unpaired at 2 m reach (4 m²).
  EXPECT_DOUBLE_EQ(truncated_cost(r, 100, 2.0), (50 * 0.04 + 50 * 4.0) / 100);
  r.correspondences = 100;
  EXPECT_DOUBLE_EQ(truncated_cost(r, 100, 2.0), 0.04);  // all paired: the fitness
  // A failed result, or no source, is infinitely bad.
  EXPECT_TRUE(std::isinf(truncated_cost(RegistrationResult{}, 100, 2.0)));
  EXPECT_TRUE(std::isinf(truncated_cost(r, 0, 2.0)));
}
