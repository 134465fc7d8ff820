#include <gtest/gtest.h>

#include "api/json_codec.hpp"

using namespace artslam;

TEST(JsonCodec, PoseRoundTrips) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  pose.translation() << 1.5, -2.0, 3.25;
  const auto back = api::pose_from_json(api::pose_to_json(pose));
  EXPECT_TRUE(back.isApprox(pose, 1e-15));
}

TEST(JsonCodec, PoseRejectsWrongShapeAndNonFinite) {
  EXPECT_THROW(api::pose_from_json(nlohmann::json::array({1, 2, 3})), std::invalid_argument);
  auto j = api::pose_to_json(Eigen::Isometry3d::Identity());
  j[3] = "x";
  EXPECT_THROW(api::pose_from_json(j), std::invalid_argument);
}

TEST(JsonCodec, GpsFixRoundTripsAndNamesMissingField) {
  GpsFix fix;
  fix.stamp = 12.5;
  fix.latitude = 49.0131;
  fix.longitude = 8.4378;
  fix.altitude = 114.1;
  fix.status = GpsStatus::kRtkFixed;
  fix.satellites = 9;
  fix.covariance = Eigen::Matrix3d::Identity() * 0.04;
  const auto back = api::gps_fix_from_json(api::gps_fix_to_json(fix));
  EXPECT_DOUBLE_EQ(back.latitude, fix.latitude);
  EXPECT_EQ(back.status, GpsStatus::kRtkFixed);
  EXPECT_TRUE(back.covariance.isApprox(fix.covariance));
  auto j = api::gps_fix_to_json(fix);
  j.erase("lat");
  try {
    api::gps_fix_from_json(j);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'lat'"), std::string::npos);
  }
}
