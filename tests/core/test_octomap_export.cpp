#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/map/octomap_export.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

// A wall 10.1 m ahead of the sensor (x = 10.1 in its frame), 6 m wide and 3 m high, points every 5 cm.
PointCloud wall_ahead() {
  PointCloud c;
  for (int i = 0; i <= 120; ++i)
    for (int k = 0; k <= 60; ++k)
      c.points.emplace_back(10.1f, -3.0f + 0.05f * static_cast<float>(i), -1.0f + 0.05f * static_cast<float>(k));
  return c;
}

enum class Cell { kUnknown, kFree, kOccupied };

Cell state(octomap::OcTree& tree, double x, double y, double z) {
  const auto* node = tree.search(x, y, z);
  if (!node) return Cell::kUnknown;
  return tree.isNodeOccupied(node) ? Cell::kOccupied : Cell::kFree;
}

}  // namespace

TEST(OccupancyOctree, RaysFreeTheSpaceBeforeTheWallsAndLeaveBehindUnknown) {
  TempDir dir;
  OccupancyOctree octree(0.2, 50.0);
  // Keyframe A at the origin looks along +x at wall A (x = 10.1), plus one return 80 m away along -y.
  PointCloud a = wall_ahead();
  a.points.emplace_back(0.1f, -80.1f, 0.1f);
  octree.insert(a, Eigen::Isometry3d::Identity());
  // Keyframe B at (0, 20, 0) turned 90° left sees its own wall ahead, which is y = 30.1 in the map.
  Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
  b.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.translation() << 0.0, 20.0, 0.0;
  octree.insert(wall_ahead(), b);
  EXPECT_EQ(octree.stats().keyframes, 2u);
  EXPECT_EQ(octree.stats().skipped_points, 0u);
  EXPECT_LT(octree.stats().rays, a.size() + wall_ahead().size());  // one ray per leaf, not per point
  EXPECT_GT(octree.stats().rays, 2u * 30 * 15);                     // at least the walls' leaves
  octree.write_binary(dir / "map.bt");

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.2);
  EXPECT_EQ(state(tree, 10.1, 0.1, 0.1), Cell::kOccupied);  // on wall A
  EXPECT_EQ(state(tree, 10.1, 2.9, 1.9), Cell::kOccupied);
  EXPECT_EQ(state(tree, 5.1, 0.1, 0.1), Cell::kFree);       // between A and its wall
  EXPECT_EQ(state(tree, 12.1, 0.1, 0.1), Cell::kUnknown);   // behind it
  EXPECT_EQ(state(tree, 0.1, 30.1, 0.1), Cell::kOccupied);  // wall B: B's pose was applied
  EXPECT_EQ(state(tree, 0.1, 25.1, 0.1), Cell::kFree);      // rays started at B's origin
  EXPECT_EQ(state(tree, 0.1, 32.1, 0.1), Cell::kUnknown);
  EXPECT_EQ(state(tree, -5.1, 10.1, 0.1), Cell::kUnknown);  // between the two, seen by neither
  // The 80 m return: free up to max_range (50 m), nothing beyond, no occupied end.
  EXPECT_EQ(state(tree, 0.1, -40.1, 0.1), Cell::kFree);
  EXPECT_EQ(state(tree, 0.1, -60.1, 0.1), Cell::kUnknown);
  EXPECT_EQ(state(tree, 0.1, -80.1, 0.1), Cell::kUnknown);
}

// Our ray casting (own de-duplication, Morton-ordered updates) must give exactly the tree of OctoMap's own
// insertPointCloud with discretize = true, for returns within max_range (beyond it, ours discretises the
// cut end rather than the far point, so the two differ by a fraction of a leaf in ray direction).
TEST(OccupancyOctree, SameTreeAsOctomapsOwnInsertion) {
  TempDir dir;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  std::vector<std::pair<PointCloud, Eigen::Isometry3d>> keyframes;
  for (int f = 0; f < 3; ++f) {
    PointCloud c = wall_ahead();
    for (int i = 0; i < 1500; ++i) c.points.emplace_back(u(rng), u(rng), 0.2f * u(rng));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.4 * f, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    pose.translation() << 1.3 * f, -0.7 * f, 0.1 * f;
    keyframes.emplace_back(c, pose);
  }
  OccupancyOctree ours(0.2, 50.0);
  octomap::OcTree reference(0.2);
  for (const auto& [cloud, pose] : keyframes) {
    ours.insert(cloud, pose);
    octomap::Pointcloud scan;
    for (const auto& q : cloud.points) {
      const Eigen::Vector3d p = pose * q.cast<double>();
      scan.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    }
    const Eigen::Vector3d o = pose.translation();
    reference.insertPointCloud(scan, octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                                      static_cast<float>(o.z())),
                               50.0, true, true);
  }
  ours.write_binary(dir / "ours.bt");
  reference.updateInnerOccupancy();
  reference.toMaxLikelihood();
  reference.prune();
  octomap::OcTree read(0.1);
  ASSERT_TRUE(read.readBinary((dir / "ours.bt").string()));
  EXPECT_EQ(read.getNumLeafNodes(), reference.getNumLeafNodes());
  std::size_t compared = 0, differ = 0;
  for (auto it = reference.begin_leafs(); it != reference.end_leafs(); ++it, ++compared) {
    const auto c = it.getCoordinate();
    const auto* node = read.search(c);
    if (!node || read.isNodeOccupied(node) != reference.isNodeOccupied(*it)) ++differ;
  }
  EXPECT_GT(compared, 10000u);
  EXPECT_EQ(differ, 0u);
}

TEST(OccupancyOctree, PointsOutsideTheCubeAreCountedNotCast) {
  OccupancyOctree octree(0.2, 10000.0);
  EXPECT_NEAR(octree.half_extent(), 6553.6, 1e-9);
  PointCloud c;
  c.points = {{5.0f, 0.0f, 0.0f}, {7000.0f, 0.0f, 0.0f}, {0.0f, std::nanf(""), 0.0f}};
  octree.insert(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(octree.stats().rays, 1u);
  EXPECT_EQ(octree.stats().skipped_points, 2u);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 0.0, -9000.0, 0.0;
  octree.insert(c, far);
  EXPECT_EQ(octree.stats().skipped_keyframes, 1u);
  EXPECT_EQ(octree.stats().skipped_points, 5u);
  EXPECT_THROW(OccupancyOctree(0.0, 50.0), std::invalid_argument);
  EXPECT_THROW(OccupancyOctree(0.2, -1.0), std::invalid_argument);
}
