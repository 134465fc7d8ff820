#pragma once
#include <cstdint>

#include "store_helpers.hpp"

// What the crash writer (tests/storage/crash_writer.cpp) writes, so the durability test can check each
// acknowledged item against what it must be.

namespace artslam::test::crash {

inline PointCloudPtr scan_cloud(std::uint64_t seq) { return random_cloud(1500, seq, 40.0); }
inline PointCloudPtr keyframe_cloud(std::uint64_t id) { return random_cloud(3000, 1000000 + id, 30.0); }
inline Eigen::Isometry3d keyframe_pose(std::uint64_t id) {
  return pose_xyz_yaw(3.0 * static_cast<double>(id), 0.5 * static_cast<double>(id % 7), 0, 0.05 * static_cast<double>(id));
}
constexpr std::uint64_t kKeyframeEvery = 3;  // scan seq % 3 == 2 also makes a keyframe
constexpr std::uint64_t kOptimizeEvery = 10;  // every 10th scan re-poses all keyframes in one transaction

}  // namespace artslam::test::crash
