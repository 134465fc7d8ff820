#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io/io_error.hpp"
#include "core/io/kitti_calib.hpp"
#include "core/io/text_parse.hpp"
#include "core/io/trajectory_io.hpp"
#include "temp_dir.hpp"

#include <fstream>
#include <iterator>

using namespace artslam;
using artslam::test::TempDir;
using artslam::test::error_of;
using artslam::test::write_text;
using ::testing::HasSubstr;

namespace {
Eigen::Isometry3d pose(double yaw, double pitch, double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  p.translation() << x, y, z;
  return p;
}

Trajectory sample_trajectory() {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    t.stamps.push_back(1317000000.0 + 0.1 * i);
    t.poses.push_back(pose(0.05 * i, 0.01 * i, 1.1 * i, -0.3 * i, 0.02 * i));
  }
  return t;
}

}  // namespace

TEST(TrajectoryIo, KittiRoundTrip) {
  TempDir dir;
  const auto t = sample_trajectory();
  write_kitti_trajectory(dir / "p.txt", t);
  const auto back = read_kitti_trajectory(dir / "p.txt");
  ASSERT_EQ(back.size(), t.size());
  EXPECT_TRUE(back.stamps.empty());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_TRUE(back.poses[i].isApprox(t.poses[i], 1e-9)) << i;
}

// The text forms are what the files hold: one parser and one writer behind both.
TEST(TrajectoryIo, KittiTextIsTheFileAndParsesAlike) {
  TempDir dir;
  const auto t = sample_trajectory();
  write_kitti_trajectory(dir / "p.txt", t);
  const std::string text = kitti_trajectory_text(t);
  std::ifstream in(dir / "p.txt");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), text);
  const auto back = parse_kitti_trajectory(text, "body");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_TRUE(back.poses[i].isApprox(t.poses[i], 1e-9)) << i;
  // CRLF, blank lines and no final line break; errors name the source and the line.
  EXPECT_EQ(parse_kitti_trajectory("1 0 0 0 0 1 0 0 0 0 1 0\r\n\n1 0 0 5 0 1 0 0 0 0 1 0", "x").size(), 2u);
  EXPECT_THAT(error_of([] { parse_kitti_trajectory("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n", "body"); }),
              HasSubstr("body:2: expected 12 numbers (3x4 pose), found 11"));
  EXPECT_TRUE(parse_kitti_trajectory("", "empty").poses.empty());
}

TEST(TextParse, SplitLinesAsGetlineDoes) {
  EXPECT_EQ(split_lines("a\nb\r\n\nc"), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_EQ(split_lines("a\n"), (std::vector<std::string>{"a"}));
  EXPECT_TRUE(split_lines("").empty());
}

TEST(TrajectoryIo, TumRoundTripKeepsMicrosecondStamps) {
  TempDir dir;
  const auto t = sample_trajectory();
  write_tum_trajectory(dir / "p.tum", t);
  const auto back = read_tum_trajectory(dir / "p.tum");
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(back.stamps[i], t.stamps[i], 1e-6);
    EXPECT_TRUE(back.poses[i].isApprox(t.poses[i], 1e-8)) << i;
  }
}

TEST(TrajectoryIo, ErrorsNameFileAndLine) {
  TempDir dir;
  write_text(dir / "k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_THAT(error_of([&] { read_kitti_trajectory(dir / "k.txt"); }), HasSubstr("k.txt:2: expected 12 numbers"));
  write_text(dir / "n.txt", "1 0 0 0 0 1 0 nan 0 0 1 0\n");
  EXPECT_THAT(error_of([&] { read_kitti_trajectory(dir / "n.txt"); }), HasSubstr("n.txt:1"));
  write_text(dir / "r.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(error_of([&] { read_kitti_trajectory(dir / "r.txt"); }), HasSubstr("not a rotation"));
  write_text(dir / "t.tum", "# comment\n1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  EXPECT_THAT(error_of([&] { read_tum_trajectory(dir / "t.tum"); }), HasSubstr("t.tum:3: timestamp goes backwards"));
  write_text(dir / "q.tum", "1.0 0 0 0 0 0 0 2\n");
  EXPECT_THAT(error_of([&] { read_tum_trajectory(dir / "q.tum"); }), HasSubstr("unit length"));
}

TEST(TrajectoryIo, CameraTruthToLidarFrame) {
  // A LiDAR moving 1 m forward (its +x) per frame; the camera (z forward, x right, y down) sees the same
  // motion as +z. Tr maps LiDAR points into the camera.
  Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
  Tr.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Tr.translation() << 0.1, -0.2, 0.3;
  Trajectory lidar_truth, camera;
  for (int i = 0; i < 5; ++i) {
    lidar_truth.poses.push_back(pose(0.1 * i, 0.0, 1.0 * i, 0.2 * i, 0.0));
    camera.poses.push_back(Tr * lidar_truth.poses.back() * Tr.inverse());
  }
  const auto lidar = camera_to_lidar(camera, Tr);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(lidar.poses[i].isApprox(lidar_truth.poses[i], 1e-12)) << i;
}

TEST(KittiCalib, ReadsRtAndTrFiles) {
  TempDir dir;
  write_text(dir / "calib_imu_to_velo.txt",
             "calib_time: 25-May-2012 16:47:16\nR: 1 0 0 0 1 0 0 0 1\nT: -0.8 0.3 -0.8\n");
  const auto T = read_kitti_rt_calib(dir / "calib_imu_to_velo.txt");
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(-0.8, 0.3, -0.8)));
  write_text(dir / "calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: 0 -1 0 0.1 0 0 -1 0.2 1 0 0 0.3\n");
  const auto Tr = read_kitti_odometry_tr(dir / "calib.txt");
  EXPECT_TRUE((Tr * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0.1, 0.2, 1.3)));
  write_text(dir / "bad.txt", "R: 1 0 0 0 1 0 0 0\nT: 0 0 0\n");
  EXPECT_THAT(error_of([&] { read_kitti_rt_calib(dir / "bad.txt"); }), HasSubstr("bad.txt:1: 'R:' needs 9 numbers"));
  write_text(dir / "nott.txt", "R: 1 0 0 0 1 0 0 0 1\n");
  EXPECT_THAT(error_of([&] { read_kitti_rt_calib(dir / "nott.txt"); }), HasSubstr("missing 'T:'"));
}

TEST(TextParse, NumbersAreStrict) {
  EXPECT_EQ(parse_numbers(" 1 -2.5e3\t+4 ")->size(), 3u);
  EXPECT_FALSE(parse_numbers("1 2x 3"));
  EXPECT_FALSE(parse_numbers("1,2"));
  EXPECT_TRUE(parse_numbers("")->empty());
}

TEST(TextParse, KittiDatetimeAcrossMidnightAndMonths) {
  const auto a = parse_kitti_datetime("2011-09-26 23:59:59.900000000");
  const auto b = parse_kitti_datetime("2011-09-27 00:00:00.100000000");
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(*b - *a, 0.2, 1e-6);
  const auto c = parse_kitti_datetime("2012-02-28 12:00:00");
  const auto d = parse_kitti_datetime("2012-03-01 12:00:00");
  EXPECT_NEAR(*d - *c, 2 * 86400.0, 1e-6);  // 2012 is a leap year
  EXPECT_NEAR(*parse_kitti_datetime("1970-01-02 00:00:01.5"), 86401.5, 1e-9);
  EXPECT_FALSE(parse_kitti_datetime("2011-09-26T13:10:51"));
  EXPECT_FALSE(parse_kitti_datetime("2011-13-26 13:10:51"));
  EXPECT_FALSE(parse_kitti_datetime("garbage"));
}
