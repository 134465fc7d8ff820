// ROS 1 bags (issue 15): a simulated drive written as a bag by an independent writer (Debian's python3-rosbag,
// tools/bags/kitti_to_ros1_bag.py) reads to the same drive as its folder, and maps to the same trajectory.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "sim/bag_checks.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::error_of;
using artslam::test::TempDir;
using ::testing::HasSubstr;

namespace {

void write_bag(const std::filesystem::path& drive, const std::filesystem::path& bag, const std::string& options = "") {
  const std::string command = "/usr/bin/python3 " ARTSLAM_SOURCE_DIR "/tools/bags/kitti_to_ros1_bag.py '" + drive.string() +
                              "' '" + bag.string() + "' " + options + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

}  // namespace

TEST(Ros1Bag, ADriveReadsTheSameFromItsBagAsFromItsFolderAndMapsTheSame) {
  TempDir dir;
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 40;
  sc.seed = 7;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset folder = open_dataset(dir / "drive");
  for (const std::string compression : {"none", "bz2", "lz4"}) {
    const auto bag_file = dir / ("drive_" + compression + ".bag");
    write_bag(dir / "drive", bag_file, "--compression " + compression);
    const Dataset bag = open_dataset(bag_file);
    EXPECT_EQ(bag.kind, DatasetKind::kRos1Bag);
    test::expect_same_drive(folder, bag, compression);
  }

  // The whole pipeline, GPS and IMU fused: the same trajectory from both (bar: 1 mm).
  const OfflineRun a = run_offline(folder, SlamConfig{});
  const OfflineRun b = run_offline(open_dataset(dir / "drive_lz4.bag"), SlamConfig{});
  const double worst = test::worst_position_difference(a, b);
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(a.loops.size(), b.loops.size());
  EXPECT_EQ(a.keyframes.size(), b.keyframes.size());
  std::printf("folder vs bag: %zu scans, worst per-scan position difference %.2e m\n", a.frames.size(), worst);
}

TEST(Ros1Bag, BadBagsAndTopicsAreClearErrors) {
  TempDir dir;
  sim::SimConfig sc;
  sc.frames = 4;
  sim::simulate_drive(sc, dir / "drive");
  write_bag(dir / "drive", dir / "d.bag");
  // A topic that does not exist, or holds another type.
  EXPECT_THAT(error_of([&] { open_dataset(dir / "d.bag", {"/nope", "", ""}); }), HasSubstr("no topic '/nope'"));
  EXPECT_THAT(error_of([&] { open_dataset(dir / "d.bag", {"/gps/fix", "", ""}); }),
              HasSubstr("holds sensor_msgs/NavSatFix, not sensor_msgs/PointCloud2"));
  // Not a bag; a bag cut short (its index is at the end: the recorder stopped).
  std::ofstream(dir / "x.bag") << "#ROSBAG V2.0\nnot really";
  EXPECT_THAT(error_of([&] { open_dataset(dir / "x.bag"); }), HasSubstr("x.bag"));
  std::filesystem::copy_file(dir / "d.bag", dir / "cut.bag");
  std::filesystem::resize_file(dir / "cut.bag", std::filesystem::file_size(dir / "d.bag") / 2);
  const std::string cut = error_of([&] { open_dataset(dir / "cut.bag"); });
  EXPECT_THAT(cut, HasSubstr("cut.bag"));
  EXPECT_NE(cut, "no error");

  // Length fields rosbag would trust (fuzz_bags: a connection header claiming 2 GB had it allocate that much),
  // and an index pointer into the middle of a record: refused before rosbag reads them.
  const std::string bytes = read_bytes(dir / "d.bag");
  const auto field = bytes.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  std::uint64_t index_pos = 0;
  std::memcpy(&index_pos, bytes.data() + field + 10, 8);
  ASSERT_LT(index_pos + 4, bytes.size());
  std::string huge = bytes;
  const std::uint32_t claim = 0x7ffffff0u;
  std::memcpy(huge.data() + index_pos, &claim, 4);
  std::ofstream(dir / "huge.bag", std::ios::binary) << huge;
  EXPECT_THAT(error_of([&] { open_dataset(dir / "huge.bag"); }), HasSubstr("has a header of 2147483632 bytes"));
  std::string astray = bytes;
  const std::uint64_t off_by_one = index_pos + 1;
  std::memcpy(astray.data() + field + 10, &off_by_one, 8);
  std::ofstream(dir / "astray.bag", std::ios::binary) << astray;
  EXPECT_THAT(error_of([&] { open_dataset(dir / "astray.bag"); }), HasSubstr("where no record starts"));
}

// The LiDAR families' point layouts and time conventions in ROS 1 bags (Debian's writer): the same points and
// intensities as the folder, per-point times as seconds from the stamp.
TEST(Ros1Bag, EachLidarFamilysPointLayoutAndTimeConventionReads) {
  TempDir dir;
  sim::SimConfig sc;
  sc.frames = 2;
  sim::simulate_drive(sc, dir / "drive");
  const auto a = open_dataset(dir / "drive").load_scan(1).cloud;
  for (const std::string family : test::kLidarFamilies) {
    write_bag(dir / "drive", dir / (family + ".bag"), "--fields " + family);
    const Dataset bag = open_dataset(dir / (family + ".bag"));
    EXPECT_THAT(bag.scan_fields, HasSubstr("per-point time"));
    test::expect_family_scan(*a, *bag.load_scan(1).cloud, family);
  }
}
