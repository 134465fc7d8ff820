#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

namespace artslam {

// The tracker's verdict on one scan: its pose in the odometry frame (frame 0 = identity) and how it
// was obtained. Every scan gets one, keyframe or not.
struct FramePose {
  std::uint64_t seq = 0;
  double stamp = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::uint64_t keyframe_id = 0;  // the keyframe it was matched against (or became)
  bool keyframe = false;          // this scan became a keyframe
  bool matched = false;           // scan-to-keyframe registration ran (false: skipped, pose from the guess)
  bool degraded = false;          // registration failed or was unsafe; the pose is the motion guess
  std::string degraded_reason;
  double fitness = std::numeric_limits<double>::quiet_NaN();  // m², when matched
};

using FramePoseConstPtr = std::shared_ptr<const FramePose>;

}  // namespace artslam
