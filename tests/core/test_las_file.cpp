// The LAS 1.4 writer (core/io/las_writer.hpp) read back field by field against the specification (ASPRS LAS 1.4
// R15: a 375-byte header, VLRs, point data record format 6 of 30 bytes), and the CRS's WKT (core/geo/crs_wkt.hpp).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include "core/geo/crs_wkt.hpp"
#include "core/io/io_error.hpp"
#include "core/io/las_writer.hpp"
#include "temp_dir.hpp"

using namespace artslam;

namespace {

std::vector<unsigned char> bytes_of(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class T>
T at(const std::vector<unsigned char>& b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

std::string text_at(const std::vector<unsigned char>& b, std::size_t offset, std::size_t n) {
  std::string s(reinterpret_cast<const char*>(b.data() + offset), n);
  return s.substr(0, s.find('\0'));
}

}  // namespace

TEST(LasWriter, WritesALas14FileOfFormat6WithItsCrsAndEveryPointToTheMillimetre) {
  artslam::test::TempDir dir;
  const auto file = dir.path() / "map.las";
  const GeoPoint origin{48.137, 11.575, 520.0};
  const Crs crs = utm_crs(origin);
  LasOptions o;
  o.offset = Eigen::Vector3d(691600, 5334800, 500);
  o.wkt = crs_wkt(crs, origin);
  o.file_source_id = 7;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-300, 300);
  std::vector<LasPoint> points;
  for (int i = 0; i < 1000; ++i) {
    LasPoint p;
    p.position = o.offset + Eigen::Vector3d(u(rng), u(rng), u(rng) / 10);
    p.intensity = static_cast<float>(i % 100) / 99.f;
    p.gps_time = 1000.0 + 0.1 * i;
    p.point_source_id = static_cast<std::uint16_t>(1 + i % 3);
    p.classification = i % 2 ? 2 : 0;
    points.push_back(p);
  }
  double rounding = 0;
  {
    LasWriter w(file, o);
    for (const auto& p : points) w.add(p);
    w.close();
    EXPECT_EQ(w.points(), 1000u);
    rounding = w.max_rounding();
  }
  EXPECT_LE(rounding, 0.0005 + 1e-9);
  const auto b = bytes_of(file);
  ASSERT_EQ(text_at(b, 0, 4), "LASF");
  EXPECT_EQ(at<std::uint16_t>(b, 4), 7);            // file source id
  EXPECT_EQ(at<std::uint16_t>(b, 6), 1u << 4);      // global encoding: WKT
  EXPECT_EQ(b[24], 1);
  EXPECT_EQ(b[25], 4);                              // version 1.4
  EXPECT_EQ(at<std::uint16_t>(b, 94), 375);         // header size
  const auto point_offset = at<std::uint32_t>(b, 96);
  EXPECT_EQ(at<std::uint32_t>(b, 100), 1u);         // VLRs
  EXPECT_EQ(b[104], 6);                             // point data record format
  EXPECT_EQ(at<std::uint16_t>(b, 105), 30);         // record length
  EXPECT_EQ(at<std::uint32_t>(b, 107), 0u);         // legacy count: 0 for format 6
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(at<double>(b, 131 + 8 * a), 0.001);
    EXPECT_EQ(at<double>(b, 155 + 8 * a), o.offset[a]);
  }
  EXPECT_EQ(at<std::uint64_t>(b, 247), 1000u);      // number of point records
  EXPECT_EQ(at<std::uint64_t>(b, 255), 1000u);      // of them first returns
  // The VLR: LASF_Projection 2112, the WKT null-terminated.
  EXPECT_EQ(text_at(b, 375 + 2, 16), "LASF_Projection");
  EXPECT_EQ(at<std::uint16_t>(b, 375 + 18), 2112);
  const auto wkt_length = at<std::uint16_t>(b, 375 + 20);
  EXPECT_EQ(text_at(b, 375 + 54, wkt_length), o.wkt);
  EXPECT_NE(o.wkt.find("AUTHORITY[\"EPSG\",\"32632\"]"), std::string::npos);
  EXPECT_EQ(point_offset, 375u + 54u + wkt_length);
  ASSERT_EQ(b.size(), point_offset + 1000u * 30u);
  // Every point, and the extents.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t r = point_offset + 30 * i;
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) p[a] = at<std::int32_t>(b, r + 4 * a) * 0.001 + o.offset[a];
    EXPECT_LE((p - points[i].position).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << i;
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    EXPECT_NEAR(at<std::uint16_t>(b, r + 12) / 65535.0, points[i].intensity, 1e-4);
    EXPECT_EQ(b[r + 14], 0x11);  // return 1 of 1
    EXPECT_EQ(b[r + 16], points[i].classification);
    EXPECT_EQ(at<std::uint16_t>(b, r + 20), points[i].point_source_id);
    EXPECT_EQ(at<double>(b, r + 22), points[i].gps_time);
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(at<double>(b, 179 + 16 * a), hi[a]);  // max x, min x, max y, ...
    EXPECT_EQ(at<double>(b, 187 + 16 * a), lo[a]);
  }
}

TEST(LasWriter, APointBeyondTheIntegerRangeIsAnErrorNamingTheFile) {
  artslam::test::TempDir dir;
  LasWriter w(dir.path() / "far.las", LasOptions{});
  LasPoint p;
  p.position = Eigen::Vector3d(5e6, 0, 0);  // 5000 km from a zero offset at 1 mm: beyond 2^31 units
  try {
    w.add(p);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("far.las"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LasWriter(dir.path() / "no" / "such" / "dir.las", LasOptions{}), IoError);
}

TEST(CrsWkt, NamesUtmEcefAndTheLocalFrameWithItsOrigin) {
  const GeoPoint origin{-33.9, 18.4, 10.0};
  const std::string utm = crs_wkt(utm_crs(origin), origin);
  EXPECT_NE(utm.find("UTM zone 34S"), std::string::npos) << utm;
  EXPECT_NE(utm.find("\"central_meridian\",21"), std::string::npos) << utm;
  EXPECT_NE(utm.find("\"false_northing\",10000000"), std::string::npos) << utm;
  EXPECT_NE(utm.find("\"32734\""), std::string::npos);
  EXPECT_NE(crs_wkt(ecef_crs(), origin).find("\"4978\""), std::string::npos);
  const std::string enu = crs_wkt(enu_crs(), origin);
  EXPECT_EQ(enu.rfind("COMPD_CS[", 0), 0u);
  EXPECT_NE(enu.find("\"latitude_of_origin\",-33.9"), std::string::npos) << enu;
  EXPECT_NE(enu.find("\"central_meridian\",18.4"), std::string::npos) << enu;
  EXPECT_NE(enu.find("Orthographic"), std::string::npos);
}
