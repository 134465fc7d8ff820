#include <gtest/gtest.h>

#include "eval_helpers.hpp"

#include <cmath>
#include <random>

#include "core/graph/pose_graph.hpp"
#include "core/util/geometry.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {
}  // namespace

// A closed square drive whose odometry turns 1° too much at every step: the loop edge back to the start
// must pull the whole trajectory onto the truth.
TEST(PoseGraph, ALoopClosureRemovesOdometryDrift) {
  const int n = 40;  // 10 steps per side of a 40 m square
  std::vector<Eigen::Isometry3d> truth{Eigen::Isometry3d::Identity()};
  std::vector<Eigen::Isometry3d> steps;
  for (int i = 1; i < n; ++i) {
    const Eigen::Isometry3d step = pose_xyz_yaw(4.0, 0, 0, i % 10 == 0 ? M_PI / 2 : 0.0);
    steps.push_back(step);
    truth.push_back(truth.back() * step);
  }
  const Eigen::Isometry3d bias = pose_xyz_yaw(0, 0, 0, M_PI / 180);
  PoseGraph graph;
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  graph.add_node(0, odom);
  graph.set_fixed(0);
  Matrix6d info = Matrix6d::Identity();
  info.topLeftCorner<3, 3>() *= 1e4;  // rotations are measured to ~0.01 rad, translations to ~1 m
  for (int i = 1; i < n; ++i) {
    const Eigen::Isometry3d measured = steps[static_cast<std::size_t>(i - 1)] * bias;
    odom = odom * measured;
    graph.add_node(static_cast<std::uint64_t>(i), odom);
    graph.add_relative(static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i), measured, info);
  }
  double before = 0;
  for (int i = 0; i < n; ++i)
    before = std::max(before, (graph.pose(static_cast<std::uint64_t>(i)).translation() - truth[static_cast<std::size_t>(i)].translation()).norm());
  // The loop: the last pose seen from the first, as registration would measure it.
  Matrix6d loop_info = 100.0 * Matrix6d::Identity();
  loop_info.topLeftCorner<3, 3>() *= 100;  // a registered loop: 0.01 rad, 0.1 m
  graph.add_relative(0, n - 1, truth.front().inverse() * truth.back(), loop_info);
  // A false loop, 30 m wrong, behind a Cauchy kernel: it must not bend the map.
  graph.add_relative(5, 25, pose_xyz_yaw(30, 0, 0, 0) * (truth[5].inverse() * truth[25]), 100.0 * Matrix6d::Identity(),
                     RobustKernel::kCauchy, 1.0);
  const auto summary = graph.optimize(100);
  EXPECT_TRUE(summary.converged);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  double after = 0;
  for (int i = 0; i < n; ++i)
    after = std::max(after, (graph.pose(static_cast<std::uint64_t>(i)).translation() - truth[static_cast<std::size_t>(i)].translation()).norm());
  EXPECT_GT(before, 10.0);  // 39° of accumulated heading error
  EXPECT_LT(after, 0.15 * before);
  EXPECT_LT((graph.pose(n - 1).inverse() * graph.pose(0)).translation().norm() -
                (truth.back().inverse() * truth.front()).translation().norm(),
            0.2);
  EXPECT_TRUE(graph.pose(0).isApprox(Eigen::Isometry3d::Identity()));  // the gauge did not move
}

TEST(PoseGraph, ExactMeasurementsAreAFixedPoint) {
  PoseGraph graph;
  std::vector<Eigen::Isometry3d> p{Eigen::Isometry3d::Identity(), pose_xyz_yaw(1, 2, 0.5, 0.3), pose_xyz_yaw(3, 1, 0, -0.4)};
  for (std::uint64_t i = 0; i < 3; ++i) graph.add_node(i, p[i]);
  graph.set_fixed(0);
  graph.add_relative(0, 1, p[0].inverse() * p[1], Matrix6d::Identity());
  graph.add_relative(1, 2, p[1].inverse() * p[2], Matrix6d::Identity());
  graph.add_relative(0, 2, p[0].inverse() * p[2], Matrix6d::Identity());
  const auto s = graph.optimize(20);
  EXPECT_LT(s.final_cost, 1e-12);
  for (std::uint64_t i = 0; i < 3; ++i) EXPECT_TRUE(graph.pose(i).isApprox(p[i], 1e-9)) << i;
}

TEST(PoseGraph, UnknownNodesAndBadInformationAreRefused) {
  PoseGraph graph;
  graph.add_node(0, Eigen::Isometry3d::Identity());
  EXPECT_THROW(graph.add_node(0, Eigen::Isometry3d::Identity()), std::invalid_argument);
  EXPECT_THROW(graph.add_relative(0, 7, Eigen::Isometry3d::Identity(), Matrix6d::Identity()), std::invalid_argument);
  graph.add_node(1, Eigen::Isometry3d::Identity());
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_THROW(graph.add_relative(0, 1, Eigen::Isometry3d::Identity(), nan), std::invalid_argument);
}

// GPS anchors a drifting chain in ENU, measured at the antenna 1.2 m from the LiDAR; one fix 80 m off
// behind a Huber kernel does not bend it.
TEST(PoseGraph, PositionPriorsAtALeverArmAnchorTheChainAndABadFixIsDownweighted) {
  const int n = 30;
  const Eigen::Vector3d lever(-0.81, 0.32, -0.80);  // KITTI-like
  std::vector<Eigen::Isometry3d> truth;
  // A curve (on a straight line, roll about the line would be unobservable from positions alone).
  for (int i = 0; i < n; ++i) {
    const double a = 0.08 * i;
    truth.push_back(pose_xyz_yaw(100 + 40 * std::sin(a), 50 + 40 * (1 - std::cos(a)), 2.0 + 0.05 * i, a));
  }
  PoseGraph graph;
  Matrix6d info = 400 * Matrix6d::Identity();  // odometry: 0.05 m and 0.05 rad between nodes

  // Odometry starts in its own frame; the back end first aligns it to ENU from the first fixes (here:
  // roughly, 1 m and 3° off), so the optimiser starts close.
  Eigen::Isometry3d odom = truth[0] * pose_xyz_yaw(1.0, -0.5, 0.2, 0.05);
  for (int i = 0; i < n; ++i) {
    const auto id = static_cast<std::uint64_t>(i);
    if (i > 0) {
      const Eigen::Isometry3d measured = (truth[id - 1].inverse() * truth[id]) * pose_xyz_yaw(0.005, 0, 0, 0.0005);  // odometry a little off
      odom = odom * measured;
      graph.add_node(id, odom);
      graph.add_relative(id - 1, id, measured, info);
    } else {
      graph.add_node(0, odom);
    }
    Eigen::Vector3d fix = truth[id] * lever;  // where the antenna was
    if (i == 17) fix += Eigen::Vector3d(80, -30, 0);
    graph.add_position_prior(id, fix, 0.04 * Eigen::Matrix3d::Identity(), lever, RobustKernel::kHuber, 1.0);
  }
  graph.optimize(100);
  double worst = 0;
  for (int i = 0; i < n; ++i)
    worst = std::max(worst, (graph.pose(static_cast<std::uint64_t>(i)).translation() - truth[static_cast<std::size_t>(i)].translation()).norm());
  EXPECT_LT(worst, 0.3);
  EXPECT_THROW(graph.add_position_prior(0, Eigen::Vector3d::Constant(std::nan("")), Eigen::Matrix3d::Identity()),
               std::invalid_argument);
  EXPECT_THROW(graph.add_position_prior(0, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()), std::invalid_argument);
}
