#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/tracking/frame_pose.hpp"

namespace artslam {

// A keyframe as the scans between keyframes need it: where the front end put it and where the graph did.
struct KeyframeAnchor {
  std::uint64_t scan_seq = 0;
  Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d optimized = Eigen::Isometry3d::Identity();
};

// Every scan's pose in the map frame. The graph moves keyframes; a scan between keyframes a and b takes the
// correction C = optimised · odometry⁻¹ interpolated between theirs (rotation by slerp, translation linearly) at
// its share of the odometry distance travelled from a to b (of the time, when the vehicle stood still), so the
// trajectory has no jump where the scans change keyframe. Scans before the first keyframe take its correction,
// after the last the last one's. `frames` (odometry poses, seq order) and `keyframes` (scan_seq order) as the
// front end gave them; without keyframes the odometry is returned.
std::vector<FramePose> corrected_scan_poses(std::vector<FramePose> frames, const std::vector<KeyframeAnchor>& keyframes);

}  // namespace artslam
