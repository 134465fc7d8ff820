// The floor detector on simulated HDL-64 sweeps, against the exact terrain of the simulator.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "core/filter/prefilter.hpp"
#include "core/floor/floor_detector.hpp"
#include "core/pipeline/backend.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using namespace artslam::sim;

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

double pitch_of(const Eigen::Isometry3d& pose) { return std::abs(std::asin(pose.linear()(2, 0))); }

}  // namespace

TEST(FloorSim, PlaneMatchesTheTerrainUnderTheVehicleOnTheRamp) {
  SimConfig config;
  config.scenario = Scenario::kHills;
  config.frames = 700;
  config.seed = 5;
  const DrivePlan plan = plan_drive(config);
  const Terrain& terrain = plan.town.world->terrain();
  const LidarSpec spec = lidar_spec(config.lidar, config.max_range);
  ASSERT_EQ(terrain.ramps().size(), 1u);
  const double ramp_deg = std::atan(terrain.ramps()[0].grade) * 180.0 / M_PI;

  // The steepest frame (on the ramp's straight part) and frames spread over the drive.
  std::size_t steepest = 0;
  for (std::size_t i = 0; i < plan.poses.size(); ++i)
    if (pitch_of(plan.poses[i]) > pitch_of(plan.poses[steepest])) steepest = i;
  ASSERT_GT(pitch_of(plan.poses[steepest]) * 180.0 / M_PI, 0.8 * ramp_deg);
  std::vector<std::size_t> frames = {steepest};
  for (std::size_t i = 50; i < plan.poses.size(); i += 150) frames.push_back(i);

  for (const std::size_t f : frames) {
    const Eigen::Isometry3d& pose = plan.poses[f];
    const auto cloud = scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, f);
    const auto filtered = prefilter(*cloud, PrefilterConfig{});
    FloorStats stats;
    const auto floor = detect_floor(*filtered, FloorConfig{}, plan.times[f], f, &stats);
    ASSERT_TRUE(floor.has_value()) << "frame " << f;
    EXPECT_EQ(floor->scan_seq, f);

    // The true ground under the vehicle, in the sensor frame: the terrain's tangent plane there.
    const Eigen::Matrix3d R = pose.linear();
    const Eigen::Vector3d ground = pose.translation() - config.sensor_height * R.col(2);
    const Eigen::Vector3d n_true = R.transpose() * terrain.normal(ground.x(), ground.y());
    const double d_true = -n_true.dot(R.transpose() * (ground - pose.translation()));
    const Eigen::Vector3d n = floor->coeffs.head<3>();
    EXPECT_LT(angle_deg(n, n_true), 1.0) << "frame " << f << " " << floor->coeffs.transpose();
    // The fit spans ~20 m of ground that is not one plane (hills, sidewalks): a few cm are expected.
    EXPECT_NEAR(floor->coeffs.w(), d_true, 0.05) << "frame " << f;
    EXPECT_FALSE(stats.rough_terrain) << "frame " << f;
    if (f == steepest) {
      // Seen from the world, the plane found is the ramp: tilted by its grade from the vertical.
      EXPECT_NEAR(angle_deg(R * n, Eigen::Vector3d::UnitZ()), ramp_deg, 1.0);
    }
  }
}

namespace {

double rmse_to(const std::vector<Eigen::Isometry3d>& truth, const std::function<Eigen::Isometry3d(std::size_t)>& pose) {
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) sum += (pose(i).translation() - truth[i].translation()).squaredNorm();
  return std::sqrt(sum / static_cast<double>(truth.size()));
}

}  // namespace

// Keyframes every second of the hilly drive (over the ramp and gentle hills, up to ~4°), each odometry
// step pitching 0.01° too far (0.12° per 100 m), floors detected in the simulated scans: the back end
// with floor edges ends no farther from the truth than without. (Hills curve: planes last ~10 m there,
// so floors barely undo pitch drift on them; what this guards is that they do not bend the drive.)
TEST(FloorSim, FloorEdgesMakeTheHillyDriveNoWorseAndUndoPitchDrift) {
  SimConfig config;
  config.scenario = Scenario::kHills;
  config.frames = 700;
  config.seed = 5;
  const DrivePlan plan = plan_drive(config);
  const LidarSpec spec = lidar_spec(config.lidar, config.max_range);
  std::vector<std::size_t> frames;
  for (std::size_t i = 0; i < config.frames; i += 10) frames.push_back(i);
  std::vector<std::optional<FloorCoeffs>> floors(frames.size());
  tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t k) {
    const auto& pose = plan.poses[frames[k]];
    const auto cloud = scan(*plan.town.world, spec, config, [&](int) { return pose; }, pose, frames[k]);
    floors[k] = detect_floor(*prefilter(*cloud, PrefilterConfig{}), FloorConfig{}, plan.times[frames[k]], frames[k]);
  });
  std::vector<Eigen::Isometry3d> truth;
  std::vector<KeyframeConstPtr> keyframes;
  double along = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    truth.push_back(plan.poses[0].inverse() * plan.poses[frames[k]]);
    if (k > 0) along += (truth[k].translation() - truth[k - 1].translation()).norm();
    auto kf = std::make_shared<Keyframe>();
    kf->id = k;
    kf->scan_seq = frames[k];
    kf->accum_distance = along;
    const Eigen::Isometry3d bias(Eigen::AngleAxisd(0.01 * M_PI / 180, Eigen::Vector3d::UnitY()));
    kf->odom = k == 0 ? truth[0] : keyframes.back()->odom * (truth[k - 1].inverse() * truth[k]) * bias;
    kf->cloud = std::make_shared<const PointCloud>();
    kf->floor = floors[k];
    keyframes.push_back(kf);
  }
  std::size_t with_floor = 0;
  for (const auto& f : floors) with_floor += f.has_value();
  EXPECT_GT(with_floor, 9 * floors.size() / 10);

  SlamConfig slam;
  slam.loop.enabled = false;  // floors alone
  const auto run = [&](bool use_floor) {
    slam.graph.use_floor = use_floor;
    auto backend = std::make_shared<BackEnd>(slam);
    for (const auto& kf : keyframes) backend->add(kf);
    backend->finish();
    return backend;
  };
  const auto on = run(true), off = run(false);
  const double odometry = rmse_to(truth, [&](std::size_t i) { return keyframes[i]->odom; });
  const double rmse_on = rmse_to(truth, [&](std::size_t i) { return on->pose(i); });
  const double rmse_off = rmse_to(truth, [&](std::size_t i) { return off->pose(i); });
  std::printf("position rmse: odometry %.3f m, floor off %.3f m, floor on %.3f m (%zu planes)\n", odometry, rmse_off,
              rmse_on, on->floor_planes());
  EXPECT_NEAR(rmse_off, odometry, 1e-6);  // nothing to optimise without floors
  EXPECT_GT(odometry, 0.5);
  EXPECT_LT(rmse_on, rmse_off);
  EXPECT_GT(on->floor_planes(), 1u);
}
