#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/ate.hpp"
#include "core/eval/evaluation.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;
using artslam::test::wiggly_path;

namespace {
Trajectory moved(const Trajectory& t, const Eigen::Isometry3d& T) {
  Trajectory out;
  for (const auto& p : t.poses) out.poses.push_back(T * p);
  return out;
}

Eigen::Isometry3d known_motion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() << 15, -7, 2;
  return T;
}

EvalOptions with_alignment(Alignment a) {
  EvalOptions o;
  o.align = a;
  return o;
}
}  // namespace

TEST(Eval, IdenticalTrajectoriesGiveZeroEverywhere) {
  const auto gt = wiggly_path(300);
  for (auto align : {Alignment::none, Alignment::se3, Alignment::sim3}) {
    const auto ev = evaluate(gt, gt, with_alignment(align));
    EXPECT_NEAR(ev.ate.stats.rmse, 0, 1e-9) << to_string(align);
    EXPECT_NEAR(ev.ate.stats.max, 0, 1e-9);
    EXPECT_NEAR(ev.rpe.trans_rmse_m, 0, 1e-9);
    EXPECT_NEAR(ev.rpe.rot_rmse_deg, 0, 1e-9);
    ASSERT_FALSE(ev.kitti.segments.empty());
    EXPECT_NEAR(ev.kitti.t_err_pct, 0, 1e-9);
    EXPECT_NEAR(ev.kitti.r_err_deg_per_100m, 0, 1e-5);  // acos near 1 resolves ~1e-8 rad only
  }
}

TEST(Eval, RigidMotionVanishesUnderSe3Alignment) {
  const auto gt = wiggly_path(200);
  const auto est = moved(gt, known_motion());
  const auto se3 = compute_ate(gt, est, Alignment::se3);
  EXPECT_LT(se3.stats.max, 1e-9);
  EXPECT_TRUE(se3.transform.rotation.isApprox(known_motion().linear().transpose(), 1e-9));
  EXPECT_GT(compute_ate(gt, est, Alignment::none).stats.rmse, 1.0);
  // The relative metrics do not see a rigid motion of the whole trajectory.
  const auto ev = evaluate(gt, est, with_alignment(Alignment::none));
  EXPECT_NEAR(ev.kitti.t_err_pct, 0, 1e-9);
  EXPECT_NEAR(ev.rpe.trans_rmse_m, 0, 1e-9);
}

TEST(Eval, PureTranslationGivesItsLengthWithoutAlignment) {
  const auto gt = wiggly_path(50);
  const auto est = moved(gt, pose_xyz_yaw(3, 4, 0));
  const auto none = compute_ate(gt, est, Alignment::none);
  EXPECT_NEAR(none.stats.rmse, 5.0, 1e-12);
  EXPECT_NEAR(none.stats.mean, 5.0, 1e-12);
  EXPECT_NEAR(none.stats.max, 5.0, 1e-12);
  EXPECT_NEAR(none.stats.std, 0.0, 1e-12);
  EXPECT_LT(compute_ate(gt, est, Alignment::se3).stats.rmse, 1e-9);
}

TEST(Eval, Sim3RecoversAKnownScale) {
  const auto gt = wiggly_path(120);
  Trajectory est = gt;  // a monocular-like estimate at half scale
  for (auto& p : est.poses) p.translation() *= 0.5;
  const auto sim3 = compute_ate(gt, est, Alignment::sim3);
  EXPECT_NEAR(sim3.transform.scale, 2.0, 1e-9);
  EXPECT_LT(sim3.stats.max, 1e-9);
  EXPECT_GT(compute_ate(gt, est, Alignment::se3).stats.rmse, 1.0);
  // RPE is taken on the aligned estimate, so sim3 also corrects its scale.
  EXPECT_LT(evaluate(gt, est, with_alignment(Alignment::sim3)).rpe.trans_rmse_m, 1e-9);
  EXPECT_GT(evaluate(gt, est, with_alignment(Alignment::se3)).rpe.trans_rmse_m, 0.1);
}

TEST(Eval, AteOfThreePosesByHand) {
  Trajectory gt, est;
  for (int i = 0; i < 3; ++i) gt.poses.push_back(pose_xyz_yaw(i, 0, 0));
  est.poses = {pose_xyz_yaw(0, 0, 0), pose_xyz_yaw(1, 3, 0), pose_xyz_yaw(2, 0, 4)};  // errors 0, 3, 4 m
  const auto r = compute_ate(gt, est, Alignment::none);
  EXPECT_DOUBLE_EQ(r.stats.rmse, std::sqrt(25.0 / 3.0));
  EXPECT_DOUBLE_EQ(r.stats.mean, 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.stats.median, 3.0);
  EXPECT_DOUBLE_EQ(r.stats.max, 4.0);
  EXPECT_NEAR(r.stats.std, std::sqrt(26.0) / 3.0, 1e-12);  // population: sqrt(25/3 − 49/9)
}

TEST(Eval, ErrorStatsMedianOfEvenCountAndEmpty) {
  EXPECT_DOUBLE_EQ(error_stats({4, 1, 3, 2}).median, 2.5);
  const auto empty = error_stats({});
  EXPECT_EQ(empty.rmse, 0);
  EXPECT_EQ(empty.max, 0);
}

TEST(Eval, AlignmentNamesRoundTrip) {
  for (auto a : {Alignment::none, Alignment::se3, Alignment::sim3})
    EXPECT_EQ(parse_alignment(to_string(a)), a);
  EXPECT_FALSE(parse_alignment("SE3").has_value());
}
