#pragma once
// What the bag tests check of every bag form (ROS 1 and ROS 2): the same drive as its folder, message for
// message; the LiDAR families' per-point times; the same trajectory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/io/dataset.hpp"
#include "core/pipeline/offline_run.hpp"

namespace artslam::test {

// Scans (three whole), stamps, GPS, IMU and the lever arm of `bag` are its folder's.
inline void expect_same_drive(const Dataset& folder, const Dataset& bag, const std::string& form) {
  SCOPED_TRACE(form);
  ASSERT_EQ(bag.size(), folder.size());
  for (std::size_t i = 0; i < bag.size(); ++i) EXPECT_NEAR(bag.stamps[i], folder.stamps[i], 1e-6) << i;
  for (const std::size_t i : {std::size_t{0}, bag.size() / 2, bag.size() - 1}) {
    const auto a = folder.load_scan(i).cloud, b = bag.load_scan(i).cloud;
    ASSERT_EQ(a->size(), b->size()) << "scan " << i;
    EXPECT_EQ(a->points, b->points);
    EXPECT_EQ(a->intensity, b->intensity);
  }
  ASSERT_EQ(bag.gps.size(), folder.gps.size());
  for (std::size_t i = 0; i < bag.gps.size(); ++i) {
    EXPECT_DOUBLE_EQ(bag.gps[i].latitude, folder.gps[i].latitude);
    EXPECT_DOUBLE_EQ(bag.gps[i].altitude, folder.gps[i].altitude);
    EXPECT_NEAR(bag.gps[i].stamp, folder.gps[i].stamp, 1e-6);
    EXPECT_EQ(bag.gps[i].status, folder.gps[i].status);
    EXPECT_TRUE(bag.gps[i].covariance.isApprox(folder.gps[i].covariance));
  }
  ASSERT_EQ(bag.imu.size(), folder.imu.size());
  ASSERT_TRUE(bag.imu[0].orientation && folder.imu[0].orientation);
  EXPECT_LT(bag.imu[0].orientation->angularDistance(*folder.imu[0].orientation), 1e-9);
  EXPECT_TRUE(bag.imu[bag.imu.size() / 2].angular_velocity.isApprox(folder.imu[folder.imu.size() / 2].angular_velocity));
  ASSERT_TRUE(bag.T_lidar_imu && folder.T_lidar_imu) << "the extrinsics come from /tf_static";
  EXPECT_TRUE(bag.T_lidar_imu->isApprox(*folder.T_lidar_imu, 1e-9));
}

// A family bag's scan (tools/bags writers' --fields): the folder scan's points and intensities, and each
// point's time the azimuth's share of a 0.1 s sweep.
inline void expect_family_scan(const PointCloud& folder, const PointCloud& bag, const std::string& family) {
  SCOPED_TRACE(family);
  ASSERT_EQ(folder.size(), bag.size());
  EXPECT_EQ(folder.points, bag.points);
  EXPECT_EQ(folder.intensity, bag.intensity);
  ASSERT_EQ(bag.time.size(), bag.size());
  double worst = 0;
  for (std::size_t i = 0; i < bag.size(); ++i) {
    const auto& p = folder.points[i];
    const double t = (std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())) + M_PI) / (2 * M_PI) * 0.1;
    worst = std::max(worst, std::abs(bag.time[i] - t));
  }
  EXPECT_LT(worst, family == "hesai" ? 1e-6 : 1e-7);  // Hesai's absolute float64 seconds hold ~0.2 µs
}

// The largest distance between the two runs' positions of the same scan.
inline double worst_position_difference(const OfflineRun& a, const OfflineRun& b) {
  EXPECT_EQ(a.frames.size(), b.frames.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.frames.size(), b.frames.size()); ++i)
    worst = std::max(worst, (a.frames[i].pose.translation() - b.frames[i].pose.translation()).norm());
  return worst;
}

inline constexpr const char* kLidarFamilies[] = {"velodyne", "ouster", "hesai", "livox"};

}  // namespace artslam::test
