#include <gtest/gtest.h>

#include "core/map/voxel_map.hpp"

using namespace artslam;

TEST(VoxelMap, MergesCloudsIntoVoxelCentroidsInTheMapFrame) {
  PointCloud a;
  a.points = {{0.01f, 0.01f, 0.01f}, {0.03f, 0.05f, 0.07f}, {1.05f, 0.0f, 0.0f}};
  a.intensity = {0.2f, 0.4f, 1.0f};
  VoxelMap map(0.1);
  map.add(a, Eigen::Isometry3d::Identity());
  Eigen::Isometry3d shifted = Eigen::Isometry3d::Identity();
  shifted.translation() << 1.0, 0.0, 0.0;  // its first point lands in the voxel of a's third
  PointCloud b;
  b.points = {{0.07f, 0.02f, 0.02f}};
  b.intensity = {0.0f};
  map.add(b, shifted);
  ASSERT_EQ(map.size(), 2u);
  const auto cloud = map.cloud();
  EXPECT_TRUE(cloud->points[0].isApprox(Eigen::Vector3f(0.02f, 0.03f, 0.04f), 1e-5f));
  EXPECT_FLOAT_EQ(cloud->intensity[0], 0.3f);
  EXPECT_TRUE(cloud->points[1].isApprox(Eigen::Vector3f(1.06f, 0.01f, 0.01f), 1e-5f));
  EXPECT_FLOAT_EQ(cloud->intensity[1], 0.5f);
}

TEST(VoxelMap, LargeExtentsDoNotOverflowAndMemoryFollowsOccupiedVoxels) {
  VoxelMap map(0.1);
  PointCloud c;
  for (int i = 0; i < 1000; ++i) c.points.emplace_back(0.05f * static_cast<float>(i % 10), 0.f, 0.f);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 50000.0, -50000.0, 10.0;  // 100 km apart: 10^6 voxels along x alone
  map.add(c, Eigen::Isometry3d::Identity());
  map.add(c, far);
  map.add(c, far);  // the same place again: no new voxels
  EXPECT_EQ(map.size(), 10u);  // 5 voxels near the origin + 5 far away
  EXPECT_THROW(VoxelMap(0.0), std::invalid_argument);
}

// Issue 14, item 4: at 1e-12 m a point 10 m away is 10^13 cells out, beyond int32; clamped, every such point
// fell into one cell (8 of 186 100 points came back). Refused instead, naming what to do.
TEST(VoxelMap, ACellIndexBeyondInt32IsRefusedNotClamped) {
  PointCloud c;
  c.points.emplace_back(10.f, 0.f, 0.f);
  c.points.emplace_back(11.f, 0.f, 0.f);
  VoxelMap tiny(1e-12);
  try {
    tiny.add(c, Eigen::Isometry3d::Identity());
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("larger voxel"), std::string::npos) << e.what();
  }
  VoxelMap fine(0.01);
  fine.add(c, Eigen::Isometry3d::Identity());
  EXPECT_EQ(fine.size(), 2u);
}
