#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/point_times.hpp"
#include "core/io/text_parse.hpp"
#include "core/io/trajectory_io.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;
using artslam::test::error_of;
using artslam::test::write_text;
using ::testing::HasSubstr;

namespace {

PointCloud make_cloud(std::size_t n) {
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) {
    const float a = static_cast<float>(i) * 0.37f;
    cloud.points.emplace_back(10.f * std::cos(a), 10.f * std::sin(a), 0.01f * static_cast<float>(i) - 1.f);
    cloud.intensity.push_back(static_cast<float>(i % 100) / 100.f);
  }
  return cloud;
}

void expect_same(const PointCloud& a, const PointCloud& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(b.intensity.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR((a.points[i] - b.points[i]).norm(), 0.f, tol) << "point " << i;
    EXPECT_NEAR(a.intensity[i], b.intensity[i], tol) << "intensity " << i;
  }
}


}  // namespace

TEST(CloudIo, KittiBinRoundTripIsExact) {
  TempDir dir;
  const auto cloud = make_cloud(1000);
  write_kitti_bin(dir / "a.bin", cloud);
  EXPECT_EQ(std::filesystem::file_size(dir / "a.bin"), 16000u);
  CloudReadReport report;
  const auto back = read_kitti_bin(dir / "a.bin", &report);
  expect_same(cloud, *back, 0.f);
  EXPECT_EQ(report.points_in_file, 1000u);
  EXPECT_EQ(report.dropped_nonfinite, 0u);
  EXPECT_EQ(count_points(dir / "a.bin"), 1000u);
}

TEST(CloudIo, KittiBinWithBadSizeNamesTheFile) {
  TempDir dir;
  write_kitti_bin(dir / "a.bin", make_cloud(10));
  std::filesystem::resize_file(dir / "a.bin", 150);
  const auto msg = error_of([&] { read_kitti_bin(dir / "a.bin"); });
  EXPECT_THAT(msg, HasSubstr("a.bin"));
  EXPECT_THAT(msg, HasSubstr("not a multiple of 16"));
}

TEST(CloudIo, NonFinitePointsAreDroppedAndCounted) {
  TempDir dir;
  auto cloud = make_cloud(10);
  cloud.points[2].x() = std::numeric_limits<float>::quiet_NaN();
  cloud.points[5].z() = std::numeric_limits<float>::infinity();
  cloud.intensity[7] = std::numeric_limits<float>::quiet_NaN();  // bad intensity alone keeps the point
  for (auto format : {0, 1}) {
    const auto file = dir / (format == 0 ? "a.bin" : "a.pcd");
    if (format == 0) write_kitti_bin(file, cloud);
    else write_pcd(file, cloud, PcdEncoding::kBinary);
    CloudReadReport report;
    const auto back = read_cloud(file, &report);
    EXPECT_EQ(back->size(), 8u) << file;
    EXPECT_EQ(report.points_in_file, 10u);
    EXPECT_EQ(report.dropped_nonfinite, 2u);
    for (const auto& p : back->points) EXPECT_TRUE(p.allFinite());
    for (float v : back->intensity) EXPECT_TRUE(std::isfinite(v));
  }
}

TEST(CloudIo, PcdRoundTripsInEveryEncoding) {
  TempDir dir;
  const auto cloud = make_cloud(5000);
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const auto file = dir / ("c" + std::to_string(static_cast<int>(enc)) + ".pcd");
    write_pcd(file, cloud, enc);
    expect_same(cloud, *read_pcd(file), enc == PcdEncoding::kAscii ? 1e-5f : 0.f);
    EXPECT_EQ(count_points(file), 5000u);
  }
}

TEST(CloudIo, PcdWithoutIntensityAndWithNaNFromText) {
  TempDir dir;
  write_text(dir / "xyz.pcd",
             "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3\nnan nan nan\n4 5 6\n");
  CloudReadReport report;
  const auto cloud = read_pcd(dir / "xyz.pcd", &report);
  ASSERT_EQ(cloud->size(), 2u);
  EXPECT_FALSE(cloud->has_intensity());
  EXPECT_EQ(cloud->points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(report.dropped_nonfinite, 1u);
}

// Scans exported from bags as PCD keep their drivers' per-point time fields; headers written here by hand, as a
// bag-to-PCD tool writes them (fields in the driver's order, time among them).
TEST(CloudIo, PcdPointTimesAreReadInEachDriversConvention) {
  TempDir dir;
  const auto pcd = [&](const std::string& name, const std::string& fields, const std::string& sizes,
                       const std::string& types, const std::string& rows) {
    write_text(dir / name, "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types +
                               "\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n" + rows);
    return dir / name;
  };
  // Velodyne: float32 seconds from the stamp, after the ring.
  auto cloud = read_pcd(pcd("velodyne.pcd", "x y z ring time", "4 4 4 2 4", "F F F U F",
                            "1 0 0 3 -0.05\n2 0 0 4 0\n3 0 0 5 0.025\n"));
  ASSERT_TRUE(cloud->has_time());
  EXPECT_FLOAT_EQ(cloud->time[0], -0.05f);
  EXPECT_FLOAT_EQ(cloud->time[2], 0.025f);
  // Ouster: uint32 nanoseconds; a float `t` would be another convention's, so it is not taken for one.
  cloud = read_pcd(pcd("ouster.pcd", "x y z intensity t", "4 4 4 4 4", "F F F F U",
                       "1 0 0 7 0\n2 0 0 8 50000000\n3 0 0 9 99000000\n"));
  ASSERT_TRUE(cloud->has_time());
  EXPECT_FLOAT_EQ(cloud->time[1], 0.05f);
  EXPECT_FLOAT_EQ(cloud->intensity[2], 9.f);
  EXPECT_FALSE(read_pcd(pcd("float_t.pcd", "x y z intensity t", "4 4 4 4 4", "F F F F F", "1 0 0 7 0\n2 0 0 8 0.5\n3 0 0 9 1\n"))
                   ->has_time());
  // Livox: uint32 offset_time in ns.
  cloud = read_pcd(pcd("livox.pcd", "x y z reflectivity offset_time", "4 4 4 1 4", "F F F U U",
                       "1 0 0 1 1000\n2 0 0 2 2000\n3 0 0 3 3000\n"));
  EXPECT_FLOAT_EQ(cloud->time[2], 3e-6f);
  // Hesai: float64 absolute seconds. A PCD has no stamp: the times count from their earliest, and the report says
  // which absolute time that is; anchor_point_times moves them to the scan's stamp.
  CloudReadReport report;
  cloud = read_pcd(pcd("hesai.pcd", "x y z intensity timestamp", "4 4 4 4 8", "F F F F F",
                       "1 0 0 7 1700000000.25\n2 0 0 8 1700000000.20\n3 0 0 9 1700000000.30\n"),
                   &report);
  ASSERT_TRUE(report.time_origin.has_value());
  EXPECT_DOUBLE_EQ(*report.time_origin, 1700000000.20);
  EXPECT_NEAR(cloud->time[0], 0.05f, 1e-6f);
  anchor_point_times(*cloud, *report.time_origin, 1700000000.30);  // stamped at the sweep's end
  EXPECT_NEAR(cloud->time[0], -0.05f, 1e-6f);
  EXPECT_NEAR(cloud->time[1], -0.10f, 1e-6f);
  EXPECT_NEAR(cloud->time[2], 0.f, 1e-6f);
}

TEST(CloudIo, PcdWritesPointTimesAndReadsThemBack) {
  TempDir dir;
  auto cloud = make_cloud(100);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.time.push_back(static_cast<float>(i) * 1e-3f - 0.05f);
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinaryCompressed}) {
    const auto file = dir / ("timed" + std::to_string(static_cast<int>(enc)) + ".pcd");
    write_pcd(file, cloud, enc);
    const auto back = read_pcd(file);
    expect_same(cloud, *back, enc == PcdEncoding::kAscii ? 1e-5f : 0.f);
    ASSERT_EQ(back->time.size(), cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) EXPECT_NEAR(back->time[i], cloud.time[i], 1e-7f);
  }
}

TEST(CloudIo, TruncatedPcdIsAnErrorNamingTheFile) {
  TempDir dir;
  for (auto enc : {PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed, PcdEncoding::kAscii}) {
    const auto file = dir / ("t" + std::to_string(static_cast<int>(enc)) + ".pcd");
    write_pcd(file, make_cloud(2000), enc);
    std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);
    EXPECT_THAT(error_of([&] { read_pcd(file); }), HasSubstr(file.filename().string()));
  }
  write_text(dir / "garbage.pcd", "this is not a point cloud\n");
  EXPECT_THAT(error_of([&] { read_pcd(dir / "garbage.pcd"); }), HasSubstr("garbage.pcd"));
  EXPECT_THAT(error_of([&] { read_pcd(dir / "missing.pcd"); }), HasSubstr("no such file"));
}

TEST(CloudIo, PlyRoundTripsAsciiAndBinary) {
  TempDir dir;
  const auto cloud = make_cloud(3000);
  for (bool binary : {false, true}) {
    const auto file = dir / (binary ? "b.ply" : "a.ply");
    write_ply(file, cloud, binary);
    expect_same(cloud, *read_ply(file), binary ? 0.f : 1e-4f);
    EXPECT_EQ(count_points(file), 3000u);
  }
}

TEST(CloudIo, TruncatedOrGarbagePlyIsAnError) {
  TempDir dir;
  for (bool binary : {false, true}) {
    const auto file = dir / (binary ? "b.ply" : "a.ply");
    write_ply(file, make_cloud(2000), binary);
    std::filesystem::resize_file(file, std::filesystem::file_size(file) / 2);
    EXPECT_THAT(error_of([&] { read_ply(file); }), HasSubstr(file.filename().string()));
  }
  write_text(dir / "garbage.ply", "this is not a point cloud\n");
  EXPECT_THAT(error_of([&] { read_ply(dir / "garbage.ply"); }), HasSubstr("garbage.ply"));
  write_text(dir / "noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\nend_header\n1\n");
  EXPECT_THAT(error_of([&] { read_ply(dir / "noxyz.ply"); }), HasSubstr("no x, y, z"));
}

TEST(CloudIo, MalformedPcdHeadersAreRefusedBeforePcl) {
  TempDir dir;
  const std::string good =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  write_text(dir / "ok.pcd", good);
  EXPECT_EQ(read_pcd(dir / "ok.pcd")->size(), 1u);
  const std::pair<std::string, std::string> cases[] = {
      {"FIELDS x y z\n", ""},                     // no FIELDS at all
      {"SIZE 4 4 4", "SIZE 4 4 3"},                // impossible size
      {"TYPE F F F", "TYPE F F"},                  // lists disagree
      {"POINTS 1", "POINTS 2"},                    // WIDTH x HEIGHT != POINTS
      {"DATA ascii", "DATA zip"},                  // unknown encoding
      {"WIDTH 1", "WIDTH -4"},                     // negative count
  };
  for (const auto& [from, to] : cases) {
    std::string text = good;
    text.replace(text.find(from), from.size(), to);
    write_text(dir / "bad.pcd", text);
    EXPECT_THAT(error_of([&] { read_pcd(dir / "bad.pcd"); }), HasSubstr("bad.pcd")) << to;
    EXPECT_THAT(error_of([&] { count_points(dir / "bad.pcd"); }), HasSubstr("bad.pcd")) << to;
  }
}

// Issue 14, item 20: PCL reads what it can of an ascii body; a line short of values, a word that is not a
// number, lines past POINTS or fewer than it are refused with the line.
TEST(CloudIo, AsciiPcdBodiesMustHoldExactlyTheDeclaredValues) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n";
  EXPECT_EQ(parse_pcd(head + "1 2 3 0.5\n4 5 6 0.25\n", "ok.pcd")->size(), 2u);
  EXPECT_EQ(parse_pcd(head + "1 2 3 0.5\n\nnan nan nan 0\n", "blank.pcd")->size(), 1u);  // blank lines, nan as PCL writes
  const std::pair<std::string, std::string> cases[] = {
      {"1 2\n3 4\n", "bad.pcd:10: 2 values; the header's FIELDS and COUNT need 4"},
      {"1 2 3 0.5\n4 5 6 0.25\n7 8 9 1\n", "bad.pcd:12: data past the header's POINTS (2)"},
      {"1 2 3 0.5\n4 5 six 0.25\n", "bad.pcd:11: 'six' is not a number"},
      {"1 2 3 0.5\n", "1 data lines, the header's POINTS is 2"},
  };
  for (const auto& c : cases)  // (clang 14 cannot capture structured bindings)
    EXPECT_THAT(error_of([&] { parse_pcd(head + c.first, "bad.pcd"); }), HasSubstr(c.second)) << c.first;
}

// Found by tests/fuzz/fuzz_clouds: a second DATA line without a value made PCL's header reader throw
// std::out_of_range (an upload's 500), and a POINTS line after the DATA line made it allocate 5 GB. PCL's
// header reader now sees only the lines our check read: what follows the first DATA line is the body (here 32
// bytes, the two points the header declares).
TEST(CloudIo, PclReadsOnlyTheHeaderLinesOurCheckRead) {
  std::string pcd = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\nDATA";
  pcd += std::string(28, '\0');
  EXPECT_EQ(parse_pcd(pcd, "choke.pcd")->size() + 0u, 2u);
  std::string huge = "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                     "POINTS 2\nDATA binary\n";
  const std::string body = "POINTS 333333333\n";
  huge += body + std::string(32 - body.size(), '\0');  // the body: 32 bytes from the DATA line's end
  EXPECT_EQ(parse_pcd(huge, "huge.pcd")->size() + 0u, 2u);
}

// Issue 14: a PCD *file* gets the same bounds as an uploaded body. The fuzzer's 890-byte header that PCL
// reads otherwise than our check (it would allocate 2 GB) is refused from a file too.
TEST(CloudIo, APcdFileIsBoundedLikeAnUpload) {
  std::string bytes =
      read_bytes(std::filesystem::path(ARTSLAM_SOURCE_DIR) / "tests/fuzz/regressions/fuzz_clouds/pcl-header-2gb-allocation");
  ASSERT_GT(bytes.size(), 100u);
  bytes.erase(0, 1);  // the harness's selector byte
  TempDir dir;
  write_text(dir / "huge.pcd", bytes);
  // One reader, one answer (an error naming the file, or the same points), and never PCL's 2 GB.
  std::size_t from_file = 0, from_bytes = 0;
  const std::string error = error_of([&] { from_file = read_pcd(dir / "huge.pcd")->size(); });
  EXPECT_EQ(error, error_of([&] { from_bytes = parse_pcd(bytes, (dir / "huge.pcd").string())->size(); }));
  EXPECT_EQ(from_file, from_bytes);
  EXPECT_LE(from_file, bytes.size());
  if (error != "no error") {
    EXPECT_THAT(error, HasSubstr("huge.pcd"));
  }
  // A good file still reads, with its header's fields.
  const std::string good = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
                           "POINTS 1\nDATA ascii\n1 2 3\n";
  write_text(dir / "good.pcd", good);
  EXPECT_EQ(read_pcd(dir / "good.pcd")->points.at(0), Eigen::Vector3f(1, 2, 3));
}

TEST(CloudIo, PlyWithDoubleCoordinatesIsRead) {
  TempDir dir;
  write_text(dir / "d.ply",
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\n"
             "property uchar intensity\nend_header\n1.5 2.5 3.5 200\n-1 -2 -3 7\n");
  const auto cloud = read_ply(dir / "d.ply");
  ASSERT_EQ(cloud->size(), 2u);
  EXPECT_EQ(cloud->points[0], Eigen::Vector3f(1.5f, 2.5f, 3.5f));
  EXPECT_FLOAT_EQ(cloud->intensity[0], 200.f);
}

TEST(CloudIo, UnknownExtensionIsRefused) {
  TempDir dir;
  write_text(dir / "a.xyz", "1 2 3\n");
  EXPECT_THAT(error_of([&] { read_cloud(dir / "a.xyz"); }), HasSubstr("unknown point cloud format"));
}

TEST(CloudIo, ShippedHdl32PairLoads) {
  const std::filesystem::path dir = std::filesystem::path(ARTSLAM_FIXTURES_DIR) / "hdl32_pair";
  const auto target = read_pcd(dir / "251370668.pcd");
  const auto source = read_pcd(dir / "251371071.pcd");
  EXPECT_EQ(target->size(), 69088u);
  EXPECT_EQ(source->size(), 69792u);
  ASSERT_TRUE(target->has_intensity());
  // HDL-32E: elevations between -30.67 and +10.67 degrees.
  for (const auto& p : target->points) {
    const double elev = std::atan2(p.z(), std::hypot(p.x(), p.y())) * 180.0 / M_PI;
    ASSERT_GT(elev, -32.0);
    ASSERT_LT(elev, 12.0);
  }
}
