// ROS 2 bags (issue 15): a simulated drive written by independent writers (npm: @mcap/core, CDR from
// @foxglove/rosmsg2-serialization, sql.js; tools/bags/kitti_to_ros2.mjs) as MCAP (compressed or not, indexed
// or not), as rosbag2 folders (MCAP, SQLite, SQLite with zstd'd messages), reads to the same drive as its
// folder and maps to the same trajectory; recordings cut short and damaged ones read as far as they can or
// fail naming what is wrong.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/text_parse.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "storage/ros2_sqlite_bag.hpp"
#include "storage/sqlite.hpp"
#include "sim/bag_checks.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::error_of;
using artslam::test::TempDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

void write_ros2(const fs::path& drive, const fs::path& out, const std::string& options = "") {
  const std::string command = ARTSLAM_NODE " " ARTSLAM_SOURCE_DIR "/tools/bags/kitti_to_ros2.mjs '" + drive.string() + "' '" +
                              out.string() + "' " + options + " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

Dataset open(const fs::path& path, const DatasetTopics& topics = {}) {
  return open_dataset(path, topics, storage::bag_openers());
}

void put_bytes(const fs::path& file, const std::string& bytes) { std::ofstream(file, std::ios::binary) << bytes; }

}  // namespace

TEST(Ros2Bag, ADriveReadsTheSameFromEachBagFormAsFromItsFolderAndMapsTheSame) {
  TempDir dir;
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 40;
  sc.seed = 7;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset folder = open(dir / "drive");
  const std::vector<std::pair<std::string, std::string>> forms = {
      {"plain.mcap", ""},
      {"zstd.mcap", "--compression zstd --chunk-size 3000000"},
      {"lz4.mcap", "--compression lz4"},
      {"unindexed.mcap", "--compression zstd --no-index"},
      {"mcap_folder", "--compression zstd"},
      {"db3_folder", "--format db3"},
      {"db3_zstd_folder", "--format db3 --compression zstd"},
  };
  for (const auto& [name, options] : forms) {
    write_ros2(dir / "drive", dir / name, options);
    const Dataset bag = open(dir / name);
    EXPECT_EQ(bag.kind, DatasetKind::kRos2Bag);
    EXPECT_EQ(bag.streams.size(), 4u);
    test::expect_same_drive(folder, bag, name);
    if (name == "unindexed.mcap") {
      EXPECT_THAT(bag.warnings, testing::Contains(HasSubstr("read by a linear scan")));
    } else {
      EXPECT_TRUE(bag.warnings.empty()) << name << ": " << bag.warnings.front();
    }
  }
  // A bare .db3 (its folder's file) reads the same.
  test::expect_same_drive(folder, open(dir / "db3_folder" / "db3_folder_0.db3"), "bare db3");

  // The whole pipeline, GPS and IMU fused: the same trajectory (bar: 1 mm) from a folder, an MCAP, a db3.
  const OfflineRun a = run_offline(folder, SlamConfig{});
  const OfflineRun b = run_offline(open(dir / "zstd.mcap"), SlamConfig{});
  const OfflineRun c = run_offline(open(dir / "db3_folder"), SlamConfig{});
  const double worst = std::max(test::worst_position_difference(a, b), test::worst_position_difference(a, c));
  EXPECT_LT(worst, 1e-3);
  EXPECT_EQ(a.loops.size(), b.loops.size());
  EXPECT_EQ(a.keyframes.size(), c.keyframes.size());
  std::printf("folder vs MCAP and db3: %zu scans, worst per-scan position difference %.2e m\n", a.frames.size(), worst);
}

// The field conventions of the LiDAR families: the same points and intensities, and per-point times as each
// family writes them (Velodyne float32 s, Ouster uint32 ns, Hesai float64 absolute, Livox uint32 ns) read as
// seconds from the stamp.
TEST(Ros2Bag, EachLidarFamilysPointLayoutAndTimeConventionReads) {
  TempDir dir;
  sim::SimConfig sc;
  sc.frames = 3;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset folder = open(dir / "drive");
  const auto a = folder.load_scan(1).cloud;
  for (const std::string family : test::kLidarFamilies) {
    write_ros2(dir / "drive", dir / (family + ".mcap"), "--fields " + family);
    const Dataset bag = open(dir / (family + ".mcap"));
    EXPECT_THAT(bag.scan_fields, HasSubstr("per-point time"));
    test::expect_family_scan(*a, *bag.load_scan(1).cloud, family);
  }
}

TEST(Ros2Bag, ARecordingCutShortReadsUpToItsLastWholeChunkAndDamageIsNamed) {
  TempDir dir;
  sim::SimConfig sc;
  sc.frames = 10;
  sim::simulate_drive(sc, dir / "drive");
  write_ros2(dir / "drive", dir / "d.mcap", "--compression zstd --chunk-size 1000000");
  const std::string whole = read_bytes(dir / "d.mcap");

  // Cut at 60 %: no footer, no summary; the whole chunks before the cut are read.
  put_bytes(dir / "cut.mcap", whole.substr(0, whole.size() * 6 / 10));
  const Dataset cut = open(dir / "cut.mcap");
  EXPECT_GE(cut.size(), 4u);
  EXPECT_LT(cut.size(), 10u);
  EXPECT_THAT(cut.warnings, testing::Contains(HasSubstr("cut short")));
  EXPECT_EQ(cut.load_scan(cut.size() - 1).cloud->size(), open(dir / "drive").load_scan(cut.size() - 1).cloud->size());

  // Not an MCAP; an unknown chunk compression; a chunk whose bytes fail its CRC.
  put_bytes(dir / "x.mcap", "not an mcap file at all");
  EXPECT_THAT(error_of([&] { open(dir / "x.mcap"); }), HasSubstr("x.mcap: not an MCAP file"));
  std::string odd = whole;
  odd.replace(odd.find("zstd"), 4, "brot");
  put_bytes(dir / "odd.mcap", odd);
  EXPECT_THAT(error_of([&] { open(dir / "odd.mcap"); }), HasSubstr("compression 'brot' is not read"));
  write_ros2(dir / "drive", dir / "plain.mcap", "--chunk-size 1000000");
  std::string damaged = read_bytes(dir / "plain.mcap");
  damaged[damaged.size() / 2] ^= 0x5a;
  put_bytes(dir / "damaged.mcap", damaged);
  EXPECT_THAT(error_of([&] {
                const Dataset d = open(dir / "damaged.mcap");
                for (std::size_t i = 0; i < d.size(); ++i) d.load_scan(i);
              }),
              HasSubstr("fail their CRC"));

  // Topics: one that does not exist, one of another type.
  EXPECT_THAT(error_of([&] { open(dir / "d.mcap", {"/nope", "", ""}); }), HasSubstr("no topic '/nope'"));
  EXPECT_THAT(error_of([&] { open(dir / "d.mcap", {"/imu/data", "", ""}); }),
              HasSubstr("holds sensor_msgs/Imu, not sensor_msgs/PointCloud2"));

  // rosbag2 folders: a listed file missing; an SQLite file that is not a bag; a db3 cut short.
  write_ros2(dir / "drive", dir / "db", "--format db3");
  fs::rename(dir / "db" / "db_0.db3", dir / "db" / "moved.db3");
  EXPECT_THAT(error_of([&] { open(dir / "db"); }), HasSubstr("db_0.db3, which is not there"));
  { storage::Database((dir / "other.db3").string()).exec_script("CREATE TABLE t(x);"); }
  EXPECT_THAT(error_of([&] { open(dir / "other.db3"); }), HasSubstr("without rosbag2's topics and messages tables"));
  const std::string db = read_bytes(dir / "db" / "moved.db3");
  put_bytes(dir / "cut.db3", db.substr(0, db.size() / 3));
  const std::string cut_db = error_of([&] {
    const Dataset d = open(dir / "cut.db3");
    for (std::size_t i = 0; i < d.size(); ++i) d.load_scan(i);
  });
  EXPECT_THAT(cut_db, HasSubstr("cut.db3"));
  EXPECT_NE(cut_db, "no error");
}
