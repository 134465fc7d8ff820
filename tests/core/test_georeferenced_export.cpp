#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/io/cloud_io.hpp"
#include "core/io/ply_double.hpp"
#include "core/map/georeferenced_export.hpp"
#include "geo_helpers.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

MapCloud enu_cloud(double extent) {
  MapCloud c;
  c.points = test::spread_points(extent, 500);
  for (std::size_t i = 0; i < c.size(); ++i) c.intensity.push_back(static_cast<float>(i % 97));
  return c;
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// ENU -> CRS file -> read back -> ENU through GeographicLib equals the input within `tolerance`.
void expect_round_trip(const GeoPoint& origin, CrsKind kind, double extent) {
  SCOPED_TRACE(std::string(to_string(kind)) + " at " + std::to_string(origin.latitude));
  TempDir dir;
  const EnuFrame frame(origin);
  const CrsTransform transform(frame, kind);
  const MapCloud enu = enu_cloud(extent);
  const CrsCloud cloud = convert_map_cloud(enu, transform);
  const auto pcd = write_georeferenced_pcd(dir / "map.pcd", cloud);
  const auto ply = write_georeferenced_ply(dir / "map.ply", cloud);
  EXPECT_EQ(pcd.points, enu.size());
  EXPECT_LT(pcd.max_rounding_m, 0.5e-3);  // within 8 km of the offset: below half a millimetre

  const CrsCloud from_pcd = read_georeferenced_pcd(dir / "map.pcd");  // through read_pcd, i.e. PCL
  const PlyDouble from_ply = read_ply_double(dir / "map.ply");
  ASSERT_EQ(from_pcd.cloud.size(), enu.size());
  ASSERT_EQ(from_ply.cloud.size(), enu.size());
  EXPECT_EQ(from_pcd.crs.epsg, transform.crs().epsg);
  EXPECT_EQ(from_pcd.crs.zone, transform.crs().zone);
  double worst_pcd = 0;
  for (std::size_t i = 0; i < enu.size(); ++i) {
    worst_pcd = std::max(worst_pcd, (transform.to_enu(from_pcd.cloud.points[i]) - enu.points[i]).norm());
    EXPECT_LT((transform.to_enu(from_ply.cloud.points[i]) - enu.points[i]).norm(), 1e-6);  // doubles: exact
    EXPECT_EQ(from_pcd.cloud.intensity[i], enu.intensity[i]);
    EXPECT_EQ(from_ply.cloud.intensity[i], enu.intensity[i]);
  }
  EXPECT_LT(worst_pcd, 1e-3);
}

}  // namespace

TEST(GeoreferencedExport, RoundTripsWithinAMillimetre) {
  for (const CrsKind kind : {CrsKind::kUtm, CrsKind::kEcef, CrsKind::kEnu}) {
    expect_round_trip({49.0, 8.4, 110.0}, kind, 5000.0);   // Karlsruhe, zone 32N
    expect_round_trip({-33.87, 151.21, 40.0}, kind, 5000.0);  // Sydney, zone 56S
    expect_round_trip({48.5, 11.97, 500.0}, kind, 5000.0);  // 2.2 km west of the 32/33 border
    expect_round_trip({0.02, 30.0, 1200.0}, kind, 5000.0);  // points on both sides of the equator
  }
}

TEST(GeoreferencedExport, SidecarDescribesTheCrsOffsetAndOrigin) {
  TempDir dir;
  const EnuFrame frame({48.5, 11.97, 500.0});
  const CrsTransform utm(frame, CrsKind::kUtm);
  const MapCloud enu = enu_cloud(5000.0);
  const CrsCloud cloud = convert_map_cloud(enu, utm);
  const auto out = write_georeferenced_pcd(dir / "map_utm.pcd", cloud);
  EXPECT_EQ(out.sidecar, dir / "map_utm.pcd.json");
  const auto j = read_json(out.sidecar);
  EXPECT_EQ(j["cloud"], "map_utm.pcd");
  EXPECT_EQ(j["crs"]["kind"], "utm");
  EXPECT_EQ(j["crs"]["epsg"], 32632);
  EXPECT_EQ(j["crs"]["zone"], 32);
  EXPECT_EQ(j["crs"]["hemisphere"], "N");
  EXPECT_EQ(j["crs"]["name"], "WGS 84 / UTM zone 32N");
  EXPECT_EQ(j["units"], "m");
  EXPECT_EQ(j["points"], enu.size());
  EXPECT_EQ(j["map_origin"]["datum"], "WGS84 ellipsoid");
  EXPECT_DOUBLE_EQ(j["map_origin"]["latitude"].get<double>(), 48.5);
  EXPECT_DOUBLE_EQ(j["map_origin"]["height"].get<double>(), 500.0);
  // The offset is a round point (100 m) within 50 m per axis of the bounding-box centre.
  Eigen::Vector3d lo = cloud.cloud.points[0], hi = lo;
  for (const auto& p : cloud.cloud.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (int k = 0; k < 3; ++k) {
    const double o = j["offset"][static_cast<std::size_t>(k)].get<double>();
    EXPECT_DOUBLE_EQ(std::fmod(o, 100.0), 0.0);
    EXPECT_LE(std::abs(o - 0.5 * (lo[k] + hi[k])), 50.0);
    EXPECT_DOUBLE_EQ(o, out.offset[k]);
  }
  EXPECT_GT(out.offset.x(), 100000.0);  // eastings and northings: the offset is doing its job
  // The PCD itself holds small numbers: stored + offset = absolute.
  const auto stored = read_pcd(dir / "map_utm.pcd");
  for (std::size_t i = 0; i < enu.size(); ++i) {
    EXPECT_LT(stored->points[i].cwiseAbs().maxCoeff(), 6000.0f);
    EXPECT_LT((stored->points[i].cast<double>() + out.offset - cloud.cloud.points[i]).norm(), 1e-3);
  }
}

TEST(GeoreferencedExport, EnuHasNoOffsetAndPclReadsThePly) {
  TempDir dir;
  const EnuFrame frame({49.0, 8.4, 110.0});
  const MapCloud enu = enu_cloud(300.0);
  const CrsCloud cloud = convert_map_cloud(enu, CrsTransform(frame, CrsKind::kEnu));
  const auto pcd = write_georeferenced_pcd(dir / "map_enu.pcd", cloud);
  EXPECT_EQ(pcd.offset, Eigen::Vector3d::Zero());
  write_georeferenced_ply(dir / "map_enu.ply", cloud);
  const auto by_pcl = read_ply(dir / "map_enu.ply");  // PCL's PLY reader: double properties, comments
  ASSERT_EQ(by_pcl->size(), enu.size());
  for (std::size_t i = 0; i < enu.size(); ++i) {
    EXPECT_LT((by_pcl->points[i].cast<double>() - enu.points[i]).norm(), 1e-4);
    EXPECT_EQ(by_pcl->intensity[i], enu.intensity[i]);
  }
  const auto ply = read_ply_double(dir / "map_enu.ply");
  ASSERT_GE(ply.comments.size(), 2u);
  EXPECT_NE(ply.comments[1].find("crs enu"), std::string::npos);
  const auto utm = read_ply_double([&] {
    write_georeferenced_ply(dir / "map_utm.ply", convert_map_cloud(enu, CrsTransform(frame, CrsKind::kUtm)));
    return dir / "map_utm.ply";
  }());
  EXPECT_NE(utm.comments[1].find("EPSG:32632"), std::string::npos);
}

TEST(GeoreferencedExport, BadFilesGiveErrorsNamingThem) {
  TempDir dir;
  const EnuFrame frame({49.0, 8.4, 110.0});
  const CrsCloud cloud = convert_map_cloud(enu_cloud(100.0), CrsTransform(frame, CrsKind::kUtm));
  write_georeferenced_pcd(dir / "a.pcd", cloud);
  std::filesystem::copy_file(dir / "a.pcd", dir / "b.pcd");
  EXPECT_NE(test::error_of([&] { read_georeferenced_pcd(dir / "b.pcd"); }).find("b.pcd.json: no sidecar"),
            std::string::npos);
  test::write_text(dir / "b.pcd.json", R"({"crs": {"kind": "utm", "zone": 99, "hemisphere": "N"}})");
  EXPECT_NE(test::error_of([&] { read_georeferenced_pcd(dir / "b.pcd"); }).find("UTM zone 99"), std::string::npos);
  test::write_text(dir / "b.pcd.json", "{not json");
  EXPECT_NE(test::error_of([&] { read_georeferenced_pcd(dir / "b.pcd"); }).find("b.pcd.json: bad sidecar"),
            std::string::npos);

  write_georeferenced_ply(dir / "a.ply", cloud);
  const auto size = std::filesystem::file_size(dir / "a.ply");
  std::filesystem::resize_file(dir / "a.ply", size - 10);
  EXPECT_NE(test::error_of([&] { read_ply_double(dir / "a.ply"); }).find("a.ply: truncated"), std::string::npos);
  test::write_text(dir / "c.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  EXPECT_NE(test::error_of([&] { read_ply_double(dir / "c.ply"); }).find("c.ply:2: format 'ascii' not supported"),
            std::string::npos);
}
