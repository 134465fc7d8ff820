#include <gtest/gtest.h>

#include "core/graph/scan_correction.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {
// Scans 1 m apart along x, every 4th a keyframe (seqs 0, 4, 8).
std::vector<FramePose> straight_frames(int n, double step = 1.0) {
  std::vector<FramePose> frames;
  for (int i = 0; i < n; ++i) {
    FramePose f;
    f.seq = static_cast<std::uint64_t>(i);
    f.stamp = 0.1 * i;
    f.pose = pose_xyz_yaw(step * i, 0, 0, 0);
    frames.push_back(f);
  }
  return frames;
}
}  // namespace

// Keyframe 0 is not moved, keyframe 4 moved 0.4 m sideways and turned: the scans between take the share of the
// correction that their distance gives, so the trajectory does not jump at keyframe 4.
TEST(ScanCorrection, ScansBetweenKeyframesTakeAnInterpolatedCorrection) {
  const auto frames = straight_frames(10);
  const Eigen::Isometry3d moved = pose_xyz_yaw(0, 0.4, 0, 0.02);
  const std::vector<KeyframeAnchor> anchors{{0, frames[0].pose, frames[0].pose},
                                            {4, frames[4].pose, moved * frames[4].pose},
                                            {8, frames[8].pose, moved * frames[8].pose}};
  const auto out = corrected_scan_poses(frames, anchors);
  ASSERT_EQ(out.size(), frames.size());
  EXPECT_TRUE(out[0].pose.isApprox(frames[0].pose));
  EXPECT_TRUE(out[4].pose.isApprox(anchors[1].optimized, 1e-12));
  EXPECT_TRUE(out[8].pose.isApprox(anchors[2].optimized, 1e-12));
  // Half way to keyframe 4: half the correction (the rotation is small, so the sideways shift is ~linear).
  const Eigen::Isometry3d half = pose_xyz_yaw(0, 0.2, 0, 0.01);
  EXPECT_LT((out[2].pose.translation() - (half * frames[2].pose).translation()).norm(), 1e-3);
  // Steps change smoothly: no jump at the keyframe change.
  for (int i = 1; i < 8; ++i) {
    const double step = (out[i].pose.translation() - out[i - 1].pose.translation()).norm();
    EXPECT_NEAR(step, 1.0, 0.12) << i;
  }
  // After the last keyframe: its correction.
  EXPECT_TRUE(out[9].pose.isApprox(moved * frames[9].pose, 1e-12));
}

TEST(ScanCorrection, StandingStillInterpolatesByTime) {
  auto frames = straight_frames(5, 0.0);
  const Eigen::Isometry3d moved = pose_xyz_yaw(1.0, 0, 0, 0);
  const std::vector<KeyframeAnchor> anchors{{0, frames[0].pose, frames[0].pose}, {4, frames[4].pose, moved}};
  const auto out = corrected_scan_poses(frames, anchors);
  EXPECT_NEAR(out[1].pose.translation().x(), 0.25, 1e-9);
  EXPECT_NEAR(out[3].pose.translation().x(), 0.75, 1e-9);
}

TEST(ScanCorrection, WithoutKeyframesTheOdometryStands) {
  const auto frames = straight_frames(3);
  const auto out = corrected_scan_poses(frames, {});
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_TRUE(out[i].pose.isApprox(frames[i].pose));
}
