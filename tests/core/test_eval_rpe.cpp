#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/rpe.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::deg;
using artslam::test::pose_xyz_yaw;
using artslam::test::straight_line;

TEST(Eval, RpeOfAKnownFrameToFrameError) {
  // Every other frame-to-frame motion of the estimate is wrong by E = (10 cm sideways, 2° of yaw).
  const auto gt = straight_line(101);
  const Eigen::Isometry3d E = pose_xyz_yaw(0, 0.1, 0, deg(2));
  Trajectory est;
  est.poses.push_back(gt.poses[0]);
  for (std::size_t i = 0; i + 1 < gt.size(); ++i) {
    Eigen::Isometry3d motion = gt.poses[i].inverse() * gt.poses[i + 1];
    if (i % 2 == 0) motion = motion * E;
    est.poses.push_back(est.poses.back() * motion);
  }
  const auto r = compute_rpe(gt, est);
  ASSERT_EQ(r.trans_m.size(), 100u);
  EXPECT_NEAR(r.trans_m[0], 0.1, 1e-12);
  EXPECT_NEAR(r.rot_deg[0], 2.0, 1e-10);
  EXPECT_NEAR(r.trans_m[1], 0.0, 1e-12);
  EXPECT_NEAR(r.trans_mean_m, 0.05, 1e-12);
  EXPECT_NEAR(r.trans_rmse_m, 0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.rot_mean_deg, 1.0, 1e-10);
  EXPECT_NEAR(r.rot_rmse_deg, 2.0 / std::sqrt(2.0), 1e-10);
}

TEST(Eval, RotationAngleIsAccurateForSmallAndLargeAngles) {
  for (double a : {1e-9, 1e-4, 0.5, 3.0}) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle(R) / a, 1.0, 1e-7) << a;
  }
  EXPECT_EQ(rotation_angle(Eigen::Matrix3d::Identity()), 0.0);
}
