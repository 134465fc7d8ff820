#include <gtest/gtest.h>

#include "core/types/keyframe.hpp"
#include "core/types/scan.hpp"

using namespace artslam;

TEST(Types, ScanSharesItsCloudWithoutCopying) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points.emplace_back(1.f, 2.f, 3.f);
  cloud->intensity.push_back(0.5f);
  Scan scan{7, 0.7, cloud};
  auto shared = std::make_shared<const Scan>(scan);
  Keyframe kf;
  kf.cloud = shared->cloud;
  EXPECT_EQ(kf.cloud.get(), cloud.get());
  EXPECT_EQ(cloud.use_count(), 4);  // cloud, scan, shared, kf
}

TEST(Types, GpsStatusOrdersFromWorstToBest) {
  EXPECT_LT(GpsStatus::kNoFix, GpsStatus::kSingle);
  EXPECT_LT(GpsStatus::kDifferential, GpsStatus::kRtkFixed);
  EXPECT_EQ(to_string(GpsStatus::kRtkFloat), "rtk_float");
}
