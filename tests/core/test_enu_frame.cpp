#include <gtest/gtest.h>

#include <cmath>

#include "core/geo/enu_frame.hpp"

using namespace artslam;

TEST(EnuFrame, OriginIsZeroAndRoundTripIsExact) {
  const EnuFrame frame({49.013141872681, 8.4378138518088, 114.07});
  EXPECT_LT(frame.to_enu(frame.origin()).norm(), 1e-9);
  const Eigen::Vector3d p(1234.5, -678.9, 12.3);
  const auto g = frame.to_geodetic(p);
  EXPECT_LT((frame.to_enu(g) - p).norm(), 1e-6);
}

TEST(EnuFrame, AxesPointEastNorthUp) {
  const EnuFrame frame({45.0, 7.0, 100.0});
  // One arc-second of latitude is ~30.9 m at 45°; of longitude ~21.9 m (WGS84).
  const Eigen::Vector3d north = frame.to_enu({45.0 + 1.0 / 3600, 7.0, 100.0});
  const Eigen::Vector3d east = frame.to_enu({45.0, 7.0 + 1.0 / 3600, 100.0});
  EXPECT_NEAR(north.y(), 30.87, 0.05);
  EXPECT_NEAR(std::abs(north.x()), 0.0, 1e-6);
  EXPECT_NEAR(east.x(), 21.89, 0.05);
  EXPECT_NEAR(frame.to_enu({45.0, 7.0, 110.0}).z(), 10.0, 1e-6);
}
