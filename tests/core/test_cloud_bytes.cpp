#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>

#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "temp_dir.hpp"

// The in-memory readers (uploads) give what the file readers give, and refuse what they refuse.

using namespace artslam;
using artslam::test::TempDir;
using artslam::test::error_of;
using ::testing::HasSubstr;

namespace {

PointCloud ring(std::size_t n) {
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) {
    const float a = static_cast<float>(i) * 0.11f;
    cloud.points.emplace_back(7.f * std::cos(a), 7.f * std::sin(a), 0.003f * static_cast<float>(i));
    cloud.intensity.push_back(static_cast<float>(i % 50));
  }
  return cloud;
}

std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void expect_equal(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.intensity.size(), b.intensity.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.points[i], b.points[i]) << "point " << i;
    EXPECT_EQ(a.intensity[i], b.intensity[i]) << "intensity " << i;
  }
}

}  // namespace

TEST(CloudBytes, KittiBinFromMemoryEqualsTheFileReader) {
  TempDir dir;
  auto cloud = ring(500);
  cloud.points[9].y() = std::numeric_limits<float>::quiet_NaN();
  write_kitti_bin(dir / "a.bin", cloud);
  CloudReadReport file_report, mem_report;
  const auto from_file = read_kitti_bin(dir / "a.bin", &file_report);
  const auto from_mem = parse_kitti_bin(bytes_of(dir / "a.bin"), "scan 4", &mem_report);
  expect_equal(*from_file, *from_mem);
  EXPECT_EQ(from_mem->size(), 499u);
  EXPECT_EQ(mem_report.points_in_file, 500u);
  EXPECT_EQ(mem_report.dropped_nonfinite, 1u);
  EXPECT_EQ(parse_kitti_bin("", "scan 5")->size(), 0u);
}

TEST(CloudBytes, KittiBinOfBadSizeNamesTheUpload) {
  const std::string body(150, '\0');
  const auto msg = error_of([&] { parse_kitti_bin(body, "scan 12"); });
  EXPECT_THAT(msg, HasSubstr("scan 12"));
  EXPECT_THAT(msg, HasSubstr("not a multiple of 16"));
}

TEST(CloudBytes, PcdFromMemoryEqualsTheFileReaderInEveryEncoding) {
  TempDir dir;
  const auto cloud = ring(2000);
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const auto file = dir / ("c" + std::to_string(static_cast<int>(enc)) + ".pcd");
    write_pcd(file, cloud, enc);
    const auto from_file = read_pcd(file);
    const auto from_mem = parse_pcd(bytes_of(file), "scan 0");
    expect_equal(*from_file, *from_mem);
    EXPECT_EQ(from_mem->size(), 2000u);
  }
}

TEST(CloudBytes, TruncatedOrMalformedPcdInMemoryIsAnErrorNamingTheUpload) {
  TempDir dir;
  for (auto enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const auto file = dir / "t.pcd";
    write_pcd(file, ring(3000), enc);
    const std::string bytes = bytes_of(file);
    // Cut inside the body, and inside the header (PCL pads binary files to a page, so a cut must be deep).
    for (std::size_t keep : {bytes.size() / 2, bytes.size() / 4, std::size_t{40}}) {
      const std::string cut = bytes.substr(0, keep);
      const auto msg = error_of([&] { parse_pcd(cut, "scan 7"); });
      EXPECT_THAT(msg, HasSubstr("scan 7")) << static_cast<int>(enc) << " keep " << keep;
    }
  }
  EXPECT_THAT(error_of([&] { parse_pcd("this is not a point cloud\n", "scan 8"); }), HasSubstr("scan 8"));
  EXPECT_THAT(error_of([&] { parse_pcd("", "scan 9"); }), HasSubstr("scan 9"));
  // A header that declares far more points than the body could hold is refused before any allocation.
  const std::string huge =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100000000000\nHEIGHT 1\n"
      "POINTS 100000000000\nDATA ascii\n1 2 3\n";
  EXPECT_THAT(error_of([&] { parse_pcd(huge, "scan 10"); }), HasSubstr("declares"));
}
