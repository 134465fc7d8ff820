// ROS messages to the project's types (issue 15): PointCloud2 layouts with known points and times, the
// errors a bad layout gives, and the CDR forms of the messages from hand-made bytes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "core/io/bag_dataset.hpp"
#include "core/io/cdr.hpp"
#include "core/io/io_error.hpp"
#include "core/io/ros_messages.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::error_of;
using ::testing::HasSubstr;

namespace {

template <class T>
void put(std::vector<std::uint8_t>& b, std::size_t at, T v) {
  if (b.size() < at + sizeof(T)) b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}

}  // namespace

// float64 coordinates, uint16 intensity, Ouster's uint32 ns time, a 32-byte record with padding: read as given.
TEST(RosMessages, APointCloud2OfAnyLayoutReadsItsPointsIntensityAndTimes) {
  PointCloud2Msg m;
  m.height = 2;
  m.width = 3;
  m.point_step = 40;
  m.row_step = 3 * 40;
  m.fields = {{"x", 0, 8, 1}, {"y", 8, 8, 1}, {"z", 16, 8, 1}, {"intensity", 26, 4, 1}, {"t", 28, 6, 1}};
  std::vector<std::uint8_t> data;
  for (int i = 0; i < 6; ++i) {
    put<double>(data, 40 * i, 1.5 * i);
    put<double>(data, 40 * i + 8, -2.0 * i);
    put<double>(data, 40 * i + 16, 0.25);
    put<std::uint16_t>(data, 40 * i + 26, static_cast<std::uint16_t>(1000 + i));
    put<std::uint32_t>(data, 40 * i + 28, static_cast<std::uint32_t>(10'000'000 * i));  // 10 ms a point
  }
  data.resize(240);
  put<double>(data, 40 * 4, std::numeric_limits<double>::quiet_NaN());  // dropped and counted
  m.data = data;
  EXPECT_EQ(point_time_field(m.fields).kind, PointTimeField::kOusterT);
  CloudReadReport report;
  const auto c = cloud_from_pointcloud2(m, "cloud", &report);
  ASSERT_EQ(c->size(), 5u);
  EXPECT_EQ(report.dropped_nonfinite, 1u);
  EXPECT_EQ(c->points[3], Eigen::Vector3f(4.5f, -6.0f, 0.25f));
  EXPECT_FLOAT_EQ(c->intensity[3], 1003.0f);
  EXPECT_FLOAT_EQ(c->time[3], 0.03f);
  EXPECT_FLOAT_EQ(c->time[4], 0.05f);  // the point after the dropped one
}

TEST(RosMessages, ABadLayoutIsAnErrorNamingTheCloud) {
  PointCloud2Msg m;
  m.height = 1;
  m.width = 2;
  m.point_step = 12;
  m.row_step = 24;
  m.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
  const std::vector<std::uint8_t> data(24, 0);
  m.data = data;
  EXPECT_EQ(cloud_from_pointcloud2(m, "c")->size(), 2u);
  auto no_z = m;
  no_z.fields.pop_back();
  EXPECT_THAT(error_of([&] { cloud_from_pointcloud2(no_z, "scan 4"); }), HasSubstr("scan 4: the point cloud has no x, y, z"));
  auto small_step = m;
  small_step.point_step = 8;
  EXPECT_THAT(error_of([&] { cloud_from_pointcloud2(small_step, "c"); }), HasSubstr("lies outside the point record"));
  auto short_data = m;
  short_data.width = 3;
  EXPECT_THAT(error_of([&] { cloud_from_pointcloud2(short_data, "c"); }), HasSubstr("data holds 24 bytes"));
  // Rows so long that height × row_step wraps past 2^64 (fuzz_bags found it spin): refused, not looped over.
  auto wrap = m;
  wrap.height = 4;
  wrap.width = 1u << 31;
  wrap.point_step = 1u << 31;  // a row of 2^62 bytes: 4 rows are 2^64, 0 once wrapped
  EXPECT_THAT(error_of([&] { cloud_from_pointcloud2(wrap, "c"); }), HasSubstr("data holds 24 bytes"));
  // 4 billion rows of no points: an empty cloud at once.
  auto empty_rows = m;
  empty_rows.width = 0;
  empty_rows.height = 0xffffffffu;
  EXPECT_EQ(cloud_from_pointcloud2(empty_rows, "c")->size(), 0u);
}

// A NavSatFix in little-endian CDR, laid out by hand: header, status (int8, uint16 aligned to 2), three
// float64 aligned to 8 from the end of the encapsulation header, the covariance and its type.
TEST(RosMessages, CdrMessagesDecodeFieldByFieldWithTheirAlignment) {
  std::vector<std::uint8_t> b = {0x00, 0x01, 0x00, 0x00};  // CDR_LE
  put<std::int32_t>(b, 4, 1700000000);
  put<std::uint32_t>(b, 8, 500000000);
  put<std::uint32_t>(b, 12, 4);  // "gps" and its NUL
  b.resize(20);
  std::memcpy(b.data() + 16, "gps\0", 4);
  put<std::int8_t>(b, 20, 2);          // status GBAS_FIX
  put<std::uint16_t>(b, 22, 1);        // service, aligned to 2
  put<double>(b, 28, 45.5);            // latitude at 24 from the body's start: offset 28
  put<double>(b, 36, 9.25);
  put<double>(b, 44, 130.0);
  for (int k = 0; k < 9; ++k) put<double>(b, 52 + 8 * k, k == 0 ? 4.0 : 0.0);
  put<std::uint8_t>(b, 124, 2);
  const NavSatFixMsg fix = navsatfix_from_cdr(b);
  EXPECT_DOUBLE_EQ(fix.stamp, 1700000000.5);
  EXPECT_EQ(fix.frame_id, "gps");
  EXPECT_EQ(fix.status, 2);
  EXPECT_EQ(fix.service, 1);
  EXPECT_DOUBLE_EQ(fix.latitude, 45.5);
  EXPECT_DOUBLE_EQ(fix.longitude, 9.25);
  EXPECT_DOUBLE_EQ(fix.altitude, 130.0);
  EXPECT_DOUBLE_EQ(fix.position_covariance[0], 4.0);
  EXPECT_EQ(fix.position_covariance_type, 2);
  // Cut short inside a field; another representation; a sequence longer than the message.
  const std::vector<std::uint8_t> cut(b.begin(), b.begin() + 40);
  EXPECT_THROW(
      {
        try {
          navsatfix_from_cdr(cut);
        } catch (const CdrError& e) {
          EXPECT_THAT(e.what(), HasSubstr("longitude"));
          throw;
        }
      },
      CdrError);
  auto pl = b;
  pl[1] = 0x03;  // PL_CDR_LE
  EXPECT_THROW(navsatfix_from_cdr(pl), CdrError);
  std::vector<std::uint8_t> tf = {0x00, 0x01, 0x00, 0x00};
  put<std::uint32_t>(tf, 4, 1000000);
  EXPECT_THROW(tf_message_from_cdr(tf), CdrError);
}

// What every bag reader does once decoded: fixes without a position (NaN, as a receiver without a fix writes)
// are dropped with a warning naming the topic, the rest sorted; the lever arm found through the static frames.
TEST(RosMessages, ABagsNonFiniteFixesAreDroppedAndItsLeverArmFoundThroughTheStaticFrames) {
  Dataset d;
  d.root = "drive.bag";
  d.streams.push_back({"/fix", "sensor_msgs/NavSatFix", 3, 0, 1, "gps"});
  for (const double stamp : {2.0, 1.0, 3.0}) {
    NavSatFixMsg m;
    m.stamp = stamp;
    m.status = 0;
    m.latitude = stamp == 1.0 ? std::numeric_limits<double>::quiet_NaN() : 45.0;
    m.position_covariance_type = 2;
    d.gps.push_back(gps_fix_from(m));
  }
  StaticTransform base_lidar, base_imu;
  base_lidar.parent = base_imu.parent = "base_link";
  base_lidar.child = "velodyne";
  base_lidar.T = Eigen::Translation3d(0, 0, 1.5) * Eigen::Isometry3d::Identity();
  base_imu.child = "imu_link";
  base_imu.T = Eigen::Translation3d(0.5, 0, 0.2) * Eigen::Isometry3d::Identity();
  finish_bag_dataset(d, "velodyne", "imu_link", "", {base_lidar, base_imu});
  ASSERT_EQ(d.gps.size(), 2u);
  EXPECT_DOUBLE_EQ(d.gps[0].stamp, 2.0);
  EXPECT_DOUBLE_EQ(d.gps[1].stamp, 3.0);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("drive.bag: /fix: 1 fixes with a position not finite, dropped"));
  ASSERT_TRUE(d.T_lidar_imu);
  // The IMU's origin seen from the LiDAR: 0.5 m ahead, 1.3 m below.
  EXPECT_TRUE(d.T_lidar_imu->translation().isApprox(Eigen::Vector3d(0.5, 0, -1.3), 1e-12));
  EXPECT_EQ(d.static_frames.size(), 2u);
}
