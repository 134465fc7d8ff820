// The floor detector on simulated HDL-64 sweeps, against the exact terrain of the simulator.
#include <gtest/gtest.h>

#include <cmath>

#include "core/filter/prefilter.hpp"
#include "core/floor/floor_detector.hpp"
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
