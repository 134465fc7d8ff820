#include <gtest/gtest.h>

#include <cmath>
#include <Eigen/Geometry>
#include <random>

#include "core/io/cloud_io.hpp"
#include "core/loop/scan_context.hpp"

using namespace artslam;

namespace {

PointCloudConstPtr fixture(const char* name) {
  return read_pcd(std::filesystem::path(ARTSLAM_FIXTURES_DIR) / "hdl32_pair" / name);
}

PointCloud transformed(const PointCloud& cloud, double yaw, const Eigen::Vector3d& t) {
  PointCloud out = cloud;
  const Eigen::Matrix3f R = Eigen::AngleAxisf(static_cast<float>(yaw), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  for (auto& p : out.points) p = R * p + t.cast<float>();
  return out;
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

}  // namespace

TEST(ScanContext, DescriptorHoldsTheHighestPointOfEachBinAndTheRingOccupancy) {
  ScanContextConfig c;
  c.rings = 4, c.sectors = 8, c.max_range = 40;
  PointCloud cloud;
  cloud.points = {{5, 0.1f, -1.0f}, {5, 0.1f, 0.5f}, {-15, 0.1f, 1.0f}, {0.1f, -25, -3.0f}, {100, 0, 0}};
  const auto sc = make_scan_context(cloud, c, 2.0);
  // (5, 0.1): ring 0, azimuth ~0 -> sector 4 ([0, 2π) starts at -π); heights +2 m: max(1.0, 2.5) = 2.5.
  EXPECT_FLOAT_EQ(sc.bins(0, 4), 2.5f);
  // (-15, 0.1): ring 1, azimuth ~π -> sector 7.
  EXPECT_FLOAT_EQ(sc.bins(1, 7), 3.0f);
  // z = -3 is below the ground offset: clamped to 0, the bin stays empty; beyond max_range: ignored.
  EXPECT_FLOAT_EQ(sc.bins.sum(), 5.5f);
  EXPECT_FLOAT_EQ(sc.ring_key(0), 1.0f / 8);
  EXPECT_FLOAT_EQ(sc.ring_key(2), 0.0f);
}

TEST(ScanContext, RecoversTheYawOfATurnedScanOfTheSamePlace) {
  const auto cloud = fixture("251370668.pcd");
  const ScanContextConfig config;  // 20 x 60, 80 m
  const auto candidate = make_scan_context(*cloud, config, 2.0);
  for (double yaw_deg : {0.0, 37.0, -100.0, 179.0}) {
    const double yaw = yaw_deg * M_PI / 180;
    const auto query = make_scan_context(transformed(*cloud, yaw, Eigen::Vector3d::Zero()), config, 2.0);
    const auto m = compare(query, candidate);
    EXPECT_LT(m.distance, 0.1) << yaw_deg;
    EXPECT_LT(std::abs(wrap(m.yaw - yaw)), 2 * M_PI / config.sectors) << yaw_deg;  // within one sector
    // The ring key hardly changes when the sensor turns (only points near sector borders move).
    EXPECT_LT((query.ring_key - candidate.ring_key).norm(), 0.1 * candidate.ring_key.norm()) << yaw_deg;
  }
}

TEST(ScanContext, SamePlaceIsCloserThanAnotherPlace) {
  const ScanContextConfig config;
  const auto target = fixture("251370668.pcd"), source = fixture("251371071.pcd");  // 0.49 m apart
  const auto a = make_scan_context(*target, config, 2.0), b = make_scan_context(*source, config, 2.0);
  const double same = compare(b, a).distance;
  // Another place: the same scan moved 30 m sideways and turned, seen through the same 80 m disc.
  const auto c = make_scan_context(transformed(*target, 1.0, {30, -20, 0}), config, 2.0);
  const double other = compare(c, a).distance;
  EXPECT_LT(same, 0.2);
  EXPECT_GT(other, same + 0.15);
  // Empty descriptors are unrelated to everything.
  const auto empty = make_scan_context(PointCloud{}, config, 2.0);
  EXPECT_DOUBLE_EQ(compare(empty, a).distance, 1.0);
}

// A revisit driven the other way, the old pass one lane pair (6 m) to the left: from the query's own
// position the grid is a poor match; rooted 6 m to its left it is the old scan turned around.
TEST(ScanContext, AShiftedRootMatchesAScanTurnedAroundAndSeenFromTheOtherLane) {
  const auto cloud = fixture("251370668.pcd");
  const ScanContextConfig config;
  const auto candidate = make_scan_context(*cloud, config, 2.0);
  const PointCloud query = transformed(*cloud, M_PI, {0, 6, 0});  // the candidate's sensor at (0, 6)
  const auto own = compare(make_scan_context(query, config, 2.0), candidate);
  const auto shifted = compare(make_scan_context(query, config, 2.0, Eigen::Vector2f(0, 6)), candidate);
  EXPECT_LT(shifted.distance, 0.1);
  EXPECT_GT(own.distance, shifted.distance + 0.2);
  EXPECT_LT(std::abs(wrap(shifted.yaw - M_PI)), 2 * M_PI / config.sectors);
}
