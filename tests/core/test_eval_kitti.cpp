#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/evaluation.hpp"
#include "core/eval/kitti_metric.hpp"
#include "core/eval/report.hpp"
#include "eval_helpers.hpp"

using namespace artslam;
using artslam::test::deg;
using artslam::test::straight_line;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

namespace {
// Mean over all segments of (distance actually covered) / (nominal length). On a line of 1 m steps
// the devkit's segment ends at the first frame strictly beyond the length: L + 1 m for L.
double mean_overshoot(const KittiResult& r) {
  double sum = 0;
  for (const auto& s : r.segments) sum += (s.length_m + 1) / s.length_m;
  return sum / static_cast<double>(r.segments.size());
}
}  // namespace

TEST(Eval, KittiScaleDriftGivesKnownPercent) {
  const auto gt = straight_line(1001);  // 1000 m, a frame every metre
  Trajectory est = gt;
  for (auto& p : est.poses) p.translation() *= 1.01;  // 1 % too long, everywhere
  const auto r = compute_kitti_metric(gt, est);

  EXPECT_FALSE(r.short_segments);
  EXPECT_THAT(r.lengths_m, ElementsAre(100, 200, 300, 400, 500, 600, 700, 800));
  // First frames 0, 10, ...; the segment of length L from frame f needs frame f + L + 1 ≤ 1000.
  std::size_t expected_segments = 0;
  for (int L = 100; L <= 800; L += 100) expected_segments += static_cast<std::size_t>((999 - L) / 10 + 1);
  EXPECT_EQ(r.segments.size(), expected_segments);  // 440
  for (const auto& s : r.segments) {
    ASSERT_EQ(s.last, s.first + static_cast<std::size_t>(s.length_m) + 1);
    EXPECT_NEAR(s.t_err, 0.01 * (s.length_m + 1) / s.length_m, 1e-12);
    EXPECT_NEAR(s.r_err, 0, 1e-9);
  }
  // 1 % of the distance covered, which is 1 m over the nominal length: 1.01 % at 100 m, 1.00125 % at 800 m.
  EXPECT_NEAR(r.t_err_pct, 1.0 * mean_overshoot(r), 1e-10);
  ASSERT_EQ(r.per_length.size(), 8u);
  EXPECT_NEAR(r.per_length.front().t_err_pct, 1.01, 1e-10);
  EXPECT_NEAR(r.per_length.back().t_err_pct, 1.00125, 1e-10);
  EXPECT_EQ(r.per_length.front().segments, 90u);
}

TEST(Eval, KittiYawDriftGivesKnownDegreesPer100m) {
  // The estimate turns an extra 0.01° every metre it drives: 1° per 100 m of nominal motion.
  const auto gt = straight_line(1001);
  Trajectory est;
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d step = artslam::test::pose_xyz_yaw(1, 0, 0, deg(0.01));
  for (std::size_t i = 0; i < gt.size(); ++i) {
    est.poses.push_back(p);
    p = p * step;
  }
  const auto r = compute_kitti_metric(gt, est);
  for (const auto& s : r.segments) EXPECT_NEAR(s.r_err, deg(0.01) * (s.length_m + 1) / s.length_m, 1e-11);
  EXPECT_NEAR(r.r_err_deg_per_100m, 1.0 * mean_overshoot(r), 1e-7);
  ASSERT_FALSE(r.per_length.empty());
  EXPECT_NEAR(r.per_length.front().r_err_deg_per_100m, 1.01, 1e-7);
  EXPECT_GT(r.t_err_pct, 0.1);  // turning also bends the path
}

TEST(Eval, KittiShortPathFallsBackToShortSegments) {
  // 100 m exactly: no frame lies strictly beyond 100 m, so no benchmark segment fits.
  const auto gt = straight_line(101);
  Trajectory est = gt;
  for (auto& p : est.poses) p.translation() *= 1.02;
  const auto r = compute_kitti_metric(gt, est);
  EXPECT_TRUE(r.short_segments);
  EXPECT_THAT(r.lengths_m, ElementsAre(10, 20, 30, 40, 50, 60, 70, 80));
  ASSERT_EQ(r.per_length.size(), 8u);
  EXPECT_NEAR(r.per_length.front().t_err_pct, 2.0 * 11.0 / 10.0, 1e-10);

  // 60 m: only the lengths that fit are listed.
  const auto r60 = compute_kitti_metric(straight_line(61), straight_line(61));
  EXPECT_THAT(r60.lengths_m, ElementsAre(10, 20, 30, 40, 50));

  // 101 m: one 100 m segment fits, so the benchmark lengths are used.
  const auto r101 = compute_kitti_metric(straight_line(102), straight_line(102));
  EXPECT_FALSE(r101.short_segments);
  EXPECT_THAT(r101.lengths_m, ElementsAre(100));
  EXPECT_EQ(r101.segments.size(), 1u);

  // And the table says so.
  const auto table = evaluation_table(evaluate(gt, est));
  EXPECT_THAT(table, HasSubstr("SHORT segments 10..80 m"));
  EXPECT_THAT(table, HasSubstr("of 10..80 m"));
}

TEST(Eval, KittiPathUnder10mHasNoScore) {
  const auto r = compute_kitti_metric(straight_line(8), straight_line(8));
  EXPECT_TRUE(r.short_segments);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_TRUE(std::isnan(r.t_err_pct));
  EXPECT_TRUE(r.lengths_m.empty());
}

TEST(Eval, DistancesAlongAccumulate) {
  const auto d = distances_along(straight_line(4, 2.5));
  EXPECT_THAT(d, ElementsAre(0, 2.5, 5, 7.5));
}
