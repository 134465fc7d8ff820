#include <gtest/gtest.h>

#include "core/eval/loop_check.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::pose_xyz_yaw;

namespace {

// Out 100 m east in 5 m steps, back west 6 m to the side (the other lane), out east again.
std::vector<Eigen::Isometry3d> out_and_back() {
  std::vector<Eigen::Isometry3d> t;
  for (int i = 0; i <= 20; ++i) t.push_back(pose_xyz_yaw(5.0 * i, 0, 0, 0));           // 0..20
  for (int i = 0; i <= 20; ++i) t.push_back(pose_xyz_yaw(100 - 5.0 * i, 6, 0, M_PI));  // 21..41
  for (int i = 1; i <= 4; ++i) t.push_back(pose_xyz_yaw(0, 6 + 30.0 * i, 0, M_PI / 2));  // 42..45 north, away
  return t;
}

LoopClosure loop_between(const std::vector<Eigen::Isometry3d>& t, std::size_t from, std::size_t to,
                         const Eigen::Isometry3d& error = Eigen::Isometry3d::Identity()) {
  LoopClosure l;
  l.from = from;
  l.to = to;
  l.relative = t[from].inverse() * t[to] * error;
  return l;
}

}  // namespace

TEST(LoopCheck, CountsRevisitPlacesAndJudgesLoopsByTheirRelativePose) {
  const auto t = out_and_back();
  // Keyframes 21.. are within 10 m of the outbound pass; those near the turn are < 25 m along from it.
  const LoopCheck none = check_loops(t, {});
  EXPECT_EQ(none.revisits, 1u);
  EXPECT_EQ(none.revisits_closed, 0u);
  ASSERT_EQ(none.missed.size(), 1u);
  EXPECT_GE(none.missed[0].first, 22u);
  EXPECT_LE(none.missed[0].first, 24u);
  EXPECT_EQ(none.missed[0].second, 41u);

  const LoopCheck good = check_loops(t, {loop_between(t, 10, 31), loop_between(t, 2, 39, pose_xyz_yaw(0.5, 0, 0, 0.03))});
  EXPECT_EQ(good.correct, 2u);
  EXPECT_EQ(good.wrong, 0u);
  EXPECT_EQ(good.revisits_closed, 1u);

  // 2 m off, or 10° off: wrong, and a wrong loop closes nothing.
  const LoopCheck bad = check_loops(t, {loop_between(t, 10, 31, pose_xyz_yaw(2, 0, 0, 0)),
                                        loop_between(t, 9, 32, pose_xyz_yaw(0, 0, 0, 10 * M_PI / 180))});
  EXPECT_EQ(bad.correct, 0u);
  EXPECT_EQ(bad.wrong, 2u);
  EXPECT_EQ(bad.revisits_closed, 0u);
  EXPECT_THROW(check_loops(t, {loop_between(t, 1, 2), LoopClosure{0, 99, {}, {}, 0, 0}}), std::invalid_argument);
}
