#include <gtest/gtest.h>

#include <random>

#include "core/registration/surface_offsets.hpp"

using namespace artslam;

namespace {

// A corner of a room: a wall facing x (x = 5), one facing y (y = 4), the floor (z = 0); points drawn
// at random, so two samples share no point.
PointCloudPtr room(const Eigen::Isometry3d& sensor_in_room, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto cloud = std::make_shared<PointCloud>();
  const Eigen::Isometry3d room_to_sensor = sensor_in_room.inverse();
  for (int i = 0; i < 6000; ++i) {
    const Eigen::Vector3d wall_x(5.0, -4 + 8 * u(rng), 0.2 + 2.8 * u(rng));
    const Eigen::Vector3d wall_y(-5 + 9.8 * u(rng), 4.0, 0.2 + 2.8 * u(rng));
    const Eigen::Vector3d floor(-5 + 9.8 * u(rng), -4 + 7.8 * u(rng), 0.0);
    for (const auto& p : {wall_x, wall_y, floor}) cloud->points.push_back((room_to_sensor * p).cast<float>());
  }
  return cloud;
}

}  // namespace

TEST(SurfaceOffsets, ReadTheShiftOfEachFacingSurfaceAndZeroAtTheTruePose) {
  RegistrationConfig config;
  config.threads = 1;
  const auto target = prepare_cloud(room(Eigen::Isometry3d::Identity(), 1), config);
  // The source sensor stands 0.3 m further along x and 0.1 m back along y: T_target_source.
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.translation() = Eigen::Vector3d(0.3, -0.1, 0.0);
  const auto source = prepare_cloud(room(truth, 2), config);

  // Placed by the identity, the source's x wall sits 0.3 m short of the target's, its y wall 0.1 m
  // beyond; the floor agrees.
  const auto at_identity = surface_offsets(*target, *source, Eigen::Isometry3d::Identity(), 1.0);
  EXPECT_NEAR(at_identity[0].median_m, -0.3, 0.01);
  EXPECT_NEAR(at_identity[1].median_m, 0.1, 0.01);
  EXPECT_NEAR(at_identity[2].median_m, 0.0, 0.01);
  for (const auto& axis : at_identity) EXPECT_GT(axis.pairs, 3000u);

  const auto at_truth = surface_offsets(*target, *source, truth, 1.0);
  for (const auto& axis : at_truth) EXPECT_NEAR(axis.median_m, 0.0, 0.01);

  // No pair within reach: nothing to read.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(100, 0, 0);
  for (const auto& axis : surface_offsets(*target, *source, far, 1.0)) EXPECT_EQ(axis.pairs, 0u);
}
