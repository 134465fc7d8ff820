#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/evaluation.hpp"
#include "core/io/dataset.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "core/util/geometry.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

struct Scores {
  double ate = 0, rpe = 0;
};

Scores scores(const Dataset& dataset, const SlamConfig& config) {
  const OfflineRun run = run_offline(dataset, config);
  Trajectory est = run.trajectory();
  est.stamps.clear();
  const Evaluation ev = evaluate(dataset.load_ground_truth(), est);
  return {ev.ate.stats.rmse, ev.rpe.trans_rmse_m};
}

}  // namespace

// Issue 15, deskew: a fast drive (15 m/s on average, up to 32 m/s, corners at 1.2 rad/s, braking and accelerating
// at 8.6 m/s²) simulated twice, once with a rolling sweep (each point taken at its own time while the vehicle
// moves, stamped at the sweep's start as an Ouster stamps it, times beside the scans), once without; both with a
// 100 Hz INS (gyro, accelerometer, orientation). Deskewed, the swept drive scores as the unswept one within the
// bars below; left skewed it is far worse. ~25 s in Release on 2 cores.
TEST(DeskewSim, FastDriveWithARollingSweepScoresAsWithoutTheSweep) {
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 100;
  sc.speed_mps = 15.0;
  sc.seed = 3;
  sc.imu_rate_hz = 100.0;
  TempDir still, swept;
  sim::simulate_drive(sc, still.path());
  sc.rolling_sweep = true;
  sim::simulate_drive(sc, swept.path());
  const Dataset unswept_drive = open_dataset(still.path()), swept_drive = open_dataset(swept.path());
  ASSERT_TRUE(swept_drive.load_scan(0).cloud->has_time());

  // The drive is fast and turns.
  const Trajectory truth = swept_drive.load_ground_truth();
  double length = 0, max_turn_rate = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Eigen::Isometry3d step = truth.poses[i - 1].inverse() * truth.poses[i];
    length += step.translation().norm();
    max_turn_rate = std::max(max_turn_rate, rotation_angle(step.linear()) * sc.rate_hz);
  }
  ASSERT_GE(length / (static_cast<double>(sc.frames - 1) / sc.rate_hz), 15.0);
  ASSERT_GT(max_turn_rate, 1.0);

  SlamConfig config;
  config.run.threaded = false;
  const Scores reference = scores(unswept_drive, config);
  const Scores deskewed = scores(swept_drive, config);
  config.prefilter.deskew = DeskewMode::kOff;
  const Scores skewed = scores(swept_drive, config);
  std::printf("ATE / RPE (m): unswept %.4f / %.4f, deskewed %.4f / %.4f, not deskewed %.4f / %.4f\n", reference.ate,
              reference.rpe, deskewed.ate, deskewed.rpe, skewed.ate, skewed.rpe);

  // The bars: at least twice as good as without deskew, and within 20 % of the unswept drive (measured:
  // ATE 0.0041 m against 0.0067 m unswept and 0.51 m skewed; frame RPE 0.0018 m against 0.0017 m and 0.082 m).
  EXPECT_LT(2.0 * deskewed.ate, skewed.ate);
  EXPECT_LT(2.0 * deskewed.rpe, skewed.rpe);
  EXPECT_LT(deskewed.ate, 1.2 * reference.ate);
  EXPECT_LT(deskewed.rpe, 1.2 * reference.rpe);
}
