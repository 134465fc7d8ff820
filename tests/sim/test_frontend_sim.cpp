#include <gtest/gtest.h>

#include "core/eval/evaluation.hpp"
#include "core/io/dataset.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/tracking/pretracker.hpp"
#include "core/temp_dir.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::TempDir;

// End to end: a simulated drive with exact truth, through the whole front end, meets an accuracy bound;
// threaded and sequential runs agree.
TEST(FrontEndSim, LoopDriveMeetsAccuracyBoundThreadedAndSequential) {
  TempDir dir;
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 120;
  sc.seed = 21;
  sim::simulate_drive(sc, dir.path());
  const Dataset dataset = open_dataset(dir.path());
  const Trajectory truth = dataset.load_ground_truth();

  SlamConfig config;
  config.run.threaded = false;
  const OfflineRun sequential = run_offline(dataset, config);
  config.run.threaded = true;
  const OfflineRun threaded = run_offline(dataset, config);
  ASSERT_EQ(sequential.frames.size(), 120u);
  ASSERT_EQ(threaded.frames.size(), 120u);

  Trajectory est = sequential.trajectory();
  est.stamps.clear();
  const Evaluation ev = evaluate(truth, est);
  EXPECT_LT(ev.ate.stats.rmse, 0.25) << "ATE";
  ASSERT_FALSE(ev.kitti.segments.empty());
  EXPECT_LT(ev.kitti.t_err_pct, 2.0) << "KITTI relative error on short segments";
  std::size_t degraded = 0;
  for (const auto& f : sequential.frames) degraded += f.degraded;
  EXPECT_EQ(degraded, 0u);
  EXPECT_GE(sequential.keyframes.size(), 10u);  // ~95 m at 8 m/s: keyframes every 5 m or 1 s
  EXPECT_FALSE(sequential.floors.empty());
  for (std::size_t i = 0; i < 120; ++i)
    EXPECT_LT((sequential.frames[i].pose.translation() - threaded.frames[i].pose.translation()).norm(), 0.05) << i;
}

// A car already moving 8 m per scan (40 m/s at 5 Hz) when the drive starts: the pre-tracker's first
// guess is a standstill, outside the coarse scale's basin (it converged 4.6-8.9 m off on 8 of 20 such
// simulated starts at 6-9 m per scan without the start-up step). The wider start-up step finds it.
TEST(PreTrackerSim, FindsAFastFirstMotionFromAStandstillGuess) {
  for (const std::uint64_t seed : {1u, 3u}) {
    TempDir dir;
    sim::SimConfig sc;
    sc.scenario = sim::Scenario::kNoLoop;
    sc.frames = 2;
    sc.rate_hz = 5.0;
    sc.speed_mps = 40.0;
    sc.seed = seed;
    sim::simulate_drive(sc, dir.path());
    const Dataset dataset = open_dataset(dir.path());
    const Trajectory truth = dataset.load_ground_truth();
    const Eigen::Isometry3d motion = truth.poses[0].inverse() * truth.poses[1];
    ASSERT_GT(motion.translation().norm(), 7.5);

    const SlamConfig config;
    PreTracker pretracker(config.pretracker, config.prefilter, config.registration);
    EXPECT_FALSE(pretracker.track(dataset.load_scan(0)).has_value());  // nothing to match yet
    const auto found = pretracker.track(dataset.load_scan(1));
    ASSERT_TRUE(found.has_value()) << "seed " << seed;
    EXPECT_LT((found->translation() - motion.translation()).norm(), 0.15) << "seed " << seed;
    EXPECT_LT(Eigen::AngleAxisd(found->linear().transpose() * motion.linear()).angle(), 0.01) << "seed " << seed;
  }
}
