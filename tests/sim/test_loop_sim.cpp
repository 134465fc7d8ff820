#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <cstdio>

#include "core/eval/loop_check.hpp"
#include "core/filter/prefilter.hpp"
#include "core/loop/loop_detector.hpp"
#include "core/pipeline/backend.hpp"
#include "core/util/geometry.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;

namespace {

struct LoopRun {
  std::vector<LoopClosure> loops;
  std::vector<Eigen::Isometry3d> truth;  // per keyframe
  std::vector<KeyframeConstPtr> keyframes;
};

// Keyframes every second of a simulated drive, their odometry drifting 1° of yaw per 100 m; the loop
// detector sees each as it comes.
LoopRun detect_loops(sim::Scenario scenario, std::size_t frames, std::uint64_t seed) {
  sim::SimConfig sc;
  sc.scenario = scenario;
  sc.frames = frames;
  sc.seed = seed;
  const auto plan = sim::plan_drive(sc);
  const auto spec = sim::lidar_spec(sc.lidar, sc.max_range);
  const SlamConfig config;
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < frames; i += 10) ids.push_back(i);
  std::vector<PointCloudConstPtr> clouds(ids.size());
  tbb::parallel_for(std::size_t{0}, ids.size(), [&](std::size_t k) {
    const auto& pose = plan.poses[ids[k]];
    const auto raw = sim::scan(*plan.town.world, spec, sc, [&](int) { return pose; }, pose, 1000 + ids[k]);
    clouds[k] = prefilter(*raw, config.prefilter);
  });
  LoopDetector detector(config.loop, config.registration, config.floor.sensor_height);
  LoopRun run;
  double travelled = 0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const Eigen::Isometry3d truth = plan.poses[0].inverse() * plan.poses[ids[k]];
    if (k > 0) travelled += (truth.translation() - run.truth.back().translation()).norm();
    run.truth.push_back(truth);
    auto kf = std::make_shared<Keyframe>();
    kf->id = k;
    kf->scan_seq = ids[k];
    kf->accum_distance = travelled;
    kf->cloud = clouds[k];
    const Eigen::Isometry3d drift(Eigen::AngleAxisd(travelled * 0.01 * M_PI / 180, Eigen::Vector3d::UnitZ()));
    kf->odom = drift * truth;
    if (auto loop = detector.add(kf, kf->odom)) run.loops.push_back(*loop);
    run.keyframes.push_back(kf);
  }
  return run;
}

}  // namespace

// The drive laps a rectangle, drives its first street again the same way, then two of its streets the
// other way (the old pass two lanes aside): every revisit place gets a loop, none is wrong.
TEST(LoopSim, ClosesEveryRevisitOfALoopDriveInBothDirectionsWithTheRightTransform) {
  const LoopRun run = detect_loops(sim::Scenario::kLoop, 600, 1);
  std::size_t opposite = 0;
  for (const auto& loop : run.loops) {
    opposite += rotation_angle(loop.relative.linear()) > 150 * M_PI / 180;
    std::printf("loop %llu-%llu fitness %.3f yaw %.1f deg\n", static_cast<unsigned long long>(loop.from),
                static_cast<unsigned long long>(loop.to), loop.fitness,
                std::atan2(loop.relative.linear()(1, 0), loop.relative.linear()(0, 0)) * 180 / M_PI);
    const Eigen::Isometry3d truth = run.truth[loop.from].inverse() * run.truth[loop.to];
    const Eigen::Isometry3d error = truth.inverse() * loop.relative;
    EXPECT_LT(error.translation().norm(), 0.2) << loop.from << "-" << loop.to << " fitness " << loop.fitness;
    EXPECT_LT(rotation_angle(error.linear()), 0.5 * M_PI / 180) << loop.from << "-" << loop.to;
    EXPECT_LT(loop.fitness, 0.5);
  }
  const LoopCheck check = check_loops(run.truth, run.loops);
  EXPECT_EQ(check.wrong, 0u);
  EXPECT_GE(check.revisits, 2u);  // the same-direction and the opposite-direction revisit at least
  EXPECT_EQ(check.revisits_closed, check.revisits);
  for (const auto& [a, b] : check.missed) ADD_FAILURE() << "revisit at keyframes " << a << "-" << b << " not closed";
  EXPECT_GE(opposite, 2u) << "no loop closed driving the other way";
}

TEST(LoopSim, AcceptsNoLoopOnADriveThatNeverRevisits) {
  const LoopRun run = detect_loops(sim::Scenario::kNoLoop, 600, 2);
  EXPECT_TRUE(run.loops.empty()) << run.loops.size() << " false loops";
}

TEST(LoopSim, TheBackEndPullsTheDriftedKeyframesOntoTheTruth) {
  const LoopRun run = detect_loops(sim::Scenario::kLoop, 600, 1);
  BackEnd backend{SlamConfig{}};
  for (const auto& kf : run.keyframes) backend.add(kf);
  backend.finish();
  EXPECT_GE(backend.loops().size(), 2u);
  double before = 0, after = 0;
  for (std::size_t i = 0; i < run.keyframes.size(); ++i) {
    before = std::max(before, (run.keyframes[i]->odom.translation() - run.truth[i].translation()).norm());
    after = std::max(after, (backend.pose(run.keyframes[i]->id).translation() - run.truth[i].translation()).norm());
  }
  EXPECT_GT(before, 2.0);  // 1°/100 m of yaw drift over the drive
  EXPECT_LT(after, 0.5 * before) << before;
}
