#include <gtest/gtest.h>

#include <cmath>

#include "core/eval/association.hpp"

using namespace artslam;

TEST(Eval, AssociateByIndexPairsTheCommonFrames) {
  const auto pairs = associate_by_index(5, 3);
  ASSERT_EQ(pairs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(pairs[i], (PosePair{i, i}));
}

TEST(Eval, AssociateByTimeSkipsMissingFramesAndToleratesJitter) {
  // Truth at 10 Hz without its frame 50; the estimate at the same rate, jittered by up to ±8 ms,
  // without its frame 37.
  std::vector<double> gt, est;
  for (int i = 0; i < 100; ++i) {
    if (i != 50) gt.push_back(1000.0 + 0.1 * i);
    if (i != 37) est.push_back(1000.0 + 0.1 * i + 0.008 * std::sin(1.7 * i));
  }
  const auto pairs = associate_by_time(gt, est, 0.02);
  ASSERT_EQ(pairs.size(), 98u);  // frames 37 and 50 have no partner
  for (const auto& p : pairs) {
    EXPECT_LE(std::abs(gt[p.gt] - est[p.est]), 0.02);
    EXPECT_NEAR(gt[p.gt], est[p.est], 0.0081);  // the partner of the same instant, never the neighbour
  }
  for (std::size_t k = 1; k < pairs.size(); ++k) {
    EXPECT_GT(pairs[k].est, pairs[k - 1].est);
    EXPECT_GT(pairs[k].gt, pairs[k - 1].gt);
  }
}

TEST(Eval, AssociateByTimeUsesEachPoseOnceClosestFirst) {
  // Two estimates near the same true pose: the closer one gets it, the other the next true pose in range.
  const std::vector<double> gt = {0.0, 0.03};
  const std::vector<double> est = {0.005, 0.012};
  const auto pairs = associate_by_time(gt, est, 0.02);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], (PosePair{0, 0}));
  EXPECT_EQ(pairs[1], (PosePair{1, 1}));
  EXPECT_TRUE(associate_by_time(gt, {0.5}, 0.02).empty());
}
