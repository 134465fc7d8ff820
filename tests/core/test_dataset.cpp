#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;
using artslam::test::error_of;
using artslam::test::write_text;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

PointCloud small_cloud(int i) {
  PointCloud c;
  for (int k = 0; k < 50 + i; ++k) {
    c.points.emplace_back(static_cast<float>(k), static_cast<float>(i), 1.f);
    c.intensity.push_back(0.5f);
  }
  return c;
}

std::string name10(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%010d", i);
  return buf;
}

std::string oxts_line(double lat, double lon, double alt, double yaw, int posmode, double accuracy) {
  std::ostringstream s;
  s.precision(15);
  s << lat << ' ' << lon << ' ' << alt << " 0 0 " << yaw;
  for (int k = 0; k < 17; ++k) s << " 0.1";  // velocities, accelerations, rates
  s << ' ' << accuracy << " 0.03 4 9 " << posmode << ' ' << posmode << " 0";
  return s.str();
}

// A KITTI raw drive: DATE/DATE_drive_0001_sync with the calib files in DATE/, as KITTI ships them.
fs::path make_raw_drive(const fs::path& base, int n, double metres_per_scan = 1.0) {
  const fs::path date = base / "2011_09_26";
  const fs::path drive = date / "2011_09_26_drive_0001_sync";
  fs::create_directories(drive / "velodyne_points" / "data");
  fs::create_directories(drive / "oxts" / "data");
  std::string stamps;
  const double lat0 = 49.0, lon0 = 8.4;
  for (int i = 0; i < n; ++i) {
    write_kitti_bin(drive / "velodyne_points" / "data" / (name10(i) + ".bin"), small_cloud(i));
    char t[64];
    std::snprintf(t, sizeof t, "2011-09-26 13:10:%02d.%09d\n", 50 + i / 10, (i % 10) * 100000000);
    stamps += t;
    // Driving east: a degree of longitude is R·cos(lat)·π/180 metres on the devkit's sphere.
    const double dlon = metres_per_scan * i / (6378137.0 * std::cos(lat0 * M_PI / 180.0)) * 180.0 / M_PI;
    write_text(drive / "oxts" / "data" / (name10(i) + ".txt"), oxts_line(lat0, lon0 + dlon, 100.0, 0.0, 6, 0.02) + "\n");
  }
  write_text(drive / "velodyne_points" / "timestamps.txt", stamps);
  write_text(drive / "oxts" / "timestamps.txt", stamps);
  write_text(date / "calib_imu_to_velo.txt", "calib_time: x\nR: 1 0 0 0 1 0 0 0 1\nT: -0.81 0.32 -0.80\n");
  write_text(date / "calib_velo_to_cam.txt", "R: 0 -1 0 0 0 -1 1 0 0\nT: 0 0 0\n");
  return drive;
}

fs::path make_odometry_sequence(const fs::path& base, int n) {
  const fs::path seq = base / "sequences" / "07";
  fs::create_directories(seq / "velodyne");
  std::string times, poses;
  for (int i = 0; i < n; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.bin", i);
    write_kitti_bin(seq / "velodyne" / name, small_cloud(i));
    times += std::to_string(0.1 * i) + "\n";
    // Camera moving along its z (forward) by 1 m per frame.
    poses += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(1.0 * i) + "\n";
  }
  write_text(seq / "times.txt", times);
  write_text(seq / "calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
  write_text(base / "poses" / "07.txt", poses + "1 0 0 0 0 1 0 0 0 0 1 99\n");  // truth may run past the clip
  return seq;
}


}  // namespace

TEST(Dataset, KittiRawDriveWithParentCalibAndOxts) {
  TempDir dir;
  const auto drive = make_raw_drive(dir.path(), 12);
  const auto d = open_dataset(drive);
  EXPECT_EQ(d.kind, DatasetKind::kKittiRaw);
  ASSERT_EQ(d.size(), 12u);
  EXPECT_NEAR(d.duration(), 1.1, 1e-6);
  ASSERT_EQ(d.gps.size(), 12u);
  EXPECT_EQ(d.gps[0].status, GpsStatus::kRtkFixed);
  EXPECT_NEAR(std::sqrt(d.gps[0].covariance(0, 0)), 0.02, 1e-12);
  ASSERT_TRUE(d.T_lidar_imu);
  EXPECT_TRUE(d.T_lidar_imu->translation().isApprox(Eigen::Vector3d(-0.81, 0.32, -0.80)));
  ASSERT_TRUE(d.imu[3].orientation);
  ASSERT_TRUE(d.ground_truth);
  EXPECT_EQ(d.ground_truth->kind, "oxts");
  const auto truth = d.load_ground_truth();
  ASSERT_EQ(truth.size(), 12u);
  // 1 m east per scan with yaw 0 (facing east): the LiDAR moves along its own +x.
  EXPECT_TRUE(truth.poses[0].isApprox(Eigen::Isometry3d::Identity(), 1e-9));
  EXPECT_NEAR(truth.poses[11].translation().x(), 11.0, 1e-3);
  EXPECT_NEAR(truth.poses[11].translation().y(), 0.0, 1e-6);
  const auto scan = d.load_scan(4);
  EXPECT_EQ(scan.seq, 4u);
  EXPECT_EQ(scan.cloud->size(), 54u);
  EXPECT_NEAR(scan.stamp - d.stamps[0], 0.4, 1e-6);
}

TEST(Dataset, FoundFromAParentFolder) {
  TempDir dir;
  make_raw_drive(dir / "data", 3);
  EXPECT_EQ(open_dataset(dir / "data").kind, DatasetKind::kKittiRaw);
  make_odometry_sequence(dir / "data" / "odom", 3);
  EXPECT_THAT(error_of([&] { open_dataset(dir / "data"); }), HasSubstr("holds 2 datasets; name one"));
  EXPECT_THAT(error_of([&] { open_dataset(dir / "nothing"); }), HasSubstr("not a folder"));
  fs::create_directories(dir / "empty");
  EXPECT_THAT(error_of([&] { open_dataset(dir / "empty"); }), HasSubstr("no dataset here"));
}

TEST(Dataset, KittiOdometrySequenceWithOfficialTruthLayout) {
  TempDir dir;
  const auto seq = make_odometry_sequence(dir.path(), 6);
  const auto d = open_dataset(seq);
  EXPECT_EQ(d.kind, DatasetKind::kKittiOdometry);
  EXPECT_EQ(d.size(), 6u);
  EXPECT_TRUE(d.gps.empty());
  ASSERT_TRUE(d.ground_truth);
  EXPECT_EQ(d.ground_truth->kind, "kitti_odometry_poses");
  const auto truth = d.load_ground_truth();
  ASSERT_EQ(truth.size(), 6u);
  // Camera +z is LiDAR +x under this Tr.
  EXPECT_TRUE(truth.poses[5].translation().isApprox(Eigen::Vector3d(5, 0, 0), 1e-9));
}

TEST(Dataset, PcdFolderAssumesTenHertzWithAWarning) {
  TempDir dir;
  for (int i = 0; i < 4; ++i) write_pcd(dir / ("s" + std::to_string(i) + ".pcd"), small_cloud(i));
  auto d = open_dataset(dir.path());
  EXPECT_EQ(d.kind, DatasetKind::kPcdFolder);
  EXPECT_EQ(d.size(), 4u);
  EXPECT_NEAR(d.stamps[3], 0.3, 1e-12);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("times.txt: missing; assuming 10 Hz"));
  write_text(dir / "times.txt", "5.0\n5.2\n5.4\n5.6\n");
  d = open_dataset(dir.path());
  EXPECT_TRUE(d.warnings.empty());
  EXPECT_NEAR(d.duration(), 0.6, 1e-12);
}

// A Hesai drive exported to PCD: absolute point times, the scans stamped by times.txt; load_scan gives times from
// each scan's own stamp, and `artslam info` names the convention.
TEST(Dataset, PcdFolderWithAbsolutePointTimesIsTimedFromEachStamp) {
  TempDir dir;
  for (int i = 0; i < 2; ++i) {
    const double end = 100.1 + 0.1 * i;  // each sweep stamped at its end
    write_text(dir / ("s" + std::to_string(i) + ".pcd"),
               "VERSION 0.7\nFIELDS x y z intensity timestamp\nSIZE 4 4 4 4 8\nTYPE F F F F F\nCOUNT 1 1 1 1 1\n"
               "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
               "5 0 0 1 " + std::to_string(end - 0.1) + "\n0 5 0 1 " + std::to_string(end - 0.025) + "\n");
  }
  write_text(dir / "times.txt", "100.1\n100.2\n");
  const auto d = open_dataset(dir.path());
  EXPECT_THAT(d.scan_fields, HasSubstr("timestamp:F8; per-point time: timestamp (float64 s, absolute, Hesai)"));
  const auto scan = d.load_scan(1);
  ASSERT_TRUE(scan.cloud->has_time());
  EXPECT_NEAR(scan.cloud->time[0], -0.1, 1e-5);
  EXPECT_NEAR(scan.cloud->time[1], -0.025, 1e-5);
}

TEST(Dataset, TimestampsGoingBackwardsAreAnErrorWithTheLine) {
  TempDir dir;
  const auto seq = make_odometry_sequence(dir.path(), 4);
  write_text(seq / "times.txt", "0.0\n0.1\n0.05\n0.3\n");
  EXPECT_THAT(error_of([&] { open_dataset(seq); }), HasSubstr("times.txt:3: timestamp goes backwards"));
  const auto drive = make_raw_drive(dir / "raw", 3);
  write_text(drive / "velodyne_points" / "timestamps.txt",
             "2011-09-26 13:10:51.0\n2011-09-26 13:10:50.9\n2011-09-26 13:10:51.2\n");
  EXPECT_THAT(error_of([&] { open_dataset(drive); }), HasSubstr("timestamps.txt:2: timestamp goes backwards"));
}

TEST(Dataset, MissingOrShortTimestampFilesAreNamed) {
  TempDir dir;
  const auto drive = make_raw_drive(dir.path(), 3);
  write_text(drive / "velodyne_points" / "timestamps.txt", "2011-09-26 13:10:51.0\n");
  EXPECT_THAT(error_of([&] { open_dataset(drive); }), HasSubstr("holds 1 timestamps but the drive has 3 scans"));
  fs::remove(drive / "velodyne_points" / "timestamps.txt");
  EXPECT_THAT(error_of([&] { open_dataset(drive); }), HasSubstr("timestamps.txt: missing"));
  const auto seq = make_odometry_sequence(dir / "odo", 3);
  write_text(seq / "times.txt", "0.0\nabc\n0.2\n");
  EXPECT_THAT(error_of([&] { open_dataset(seq); }), HasSubstr("times.txt:2: expected one timestamp"));
}

TEST(Dataset, ShortOxtsLineNamesFileAndLine) {
  TempDir dir;
  const auto drive = make_raw_drive(dir.path(), 3);
  write_text(drive / "oxts" / "data" / (name10(1) + ".txt"), "49.0 8.4 100 0 0 0\n");
  EXPECT_THAT(error_of([&] { open_dataset(drive); }),
              HasSubstr(name10(1) + ".txt:1: OXTS packet needs 30 values, found 6"));
}

TEST(Dataset, MissingCalibIsAWarningNotACrash) {
  TempDir dir;
  const auto drive = make_raw_drive(dir.path(), 3);
  fs::remove(drive.parent_path() / "calib_imu_to_velo.txt");
  const auto d = open_dataset(drive);
  EXPECT_FALSE(d.T_lidar_imu);
  EXPECT_FALSE(d.ground_truth);  // OXTS truth needs the lever arm
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_THAT(d.warnings[0], HasSubstr("calib_imu_to_velo.txt: missing"));
}

TEST(Dataset, CorruptScanIsReportedWhenLoaded) {
  TempDir dir;
  const auto seq = make_odometry_sequence(dir.path(), 3);
  fs::resize_file(seq / "velodyne" / "000001.bin", 17);
  const auto d = open_dataset(seq);
  EXPECT_NO_THROW(d.load_scan(0));
  EXPECT_THAT(error_of([&] { d.load_scan(1); }), HasSubstr("000001.bin: size 17 bytes is not a multiple of 16"));
  EXPECT_THAT(error_of([&] { d.load_scan(9); }), HasSubstr("scan 9 does not exist"));
}

TEST(Dataset, SimulatorGroundTruthLayoutIsFound) {
  TempDir dir;
  const auto drive = make_raw_drive(dir.path(), 3);
  write_text(drive / "groundtruth" / "poses_lidar_kitti.txt",
             "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n");
  const auto d = open_dataset(drive);
  ASSERT_TRUE(d.ground_truth);
  EXPECT_EQ(d.ground_truth->kind, "lidar_poses_kitti");
  EXPECT_NEAR(d.load_ground_truth().poses[2].translation().x(), 2.0, 1e-12);
}
