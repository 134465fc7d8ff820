#include <gtest/gtest.h>

#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "core/geo/geojson.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

}  // namespace

TEST(TrajectoryGeoJson, OneVertexPerScanAtTheLidarOrigin) {
  TempDir dir;
  const EnuFrame frame({49.0, 8.4, 110.0});
  const std::vector<Eigen::Isometry3d> poses = {at(0, 0, 0), at(10, 0, 0.5, 0.3), at(1500, -2200, 12, 2.0),
                                                at(-4000, 3000, -8)};
  write_trajectory_geojson(dir / "trajectory.geojson", poses, frame);
  const auto j = read_json(dir / "trajectory.geojson");
  EXPECT_EQ(j["type"], "FeatureCollection");
  ASSERT_EQ(j["features"].size(), 1u);
  const auto& f = j["features"][0];
  EXPECT_EQ(f["type"], "Feature");
  EXPECT_EQ(f["geometry"]["type"], "LineString");
  EXPECT_EQ(f["properties"]["frames"], poses.size());
  EXPECT_EQ(f["properties"]["datum"], "WGS84");
  const auto& coords = f["geometry"]["coordinates"];
  ASSERT_EQ(coords.size(), poses.size());
  // The origin itself, exactly; then each vertex against EnuFrame::to_geodetic, [lon, lat, h].
  EXPECT_NEAR(coords[0][0].get<double>(), 8.4, 1e-12);
  EXPECT_NEAR(coords[0][1].get<double>(), 49.0, 1e-12);
  EXPECT_NEAR(coords[0][2].get<double>(), 110.0, 1e-9);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const GeoPoint g = frame.to_geodetic(poses[i].translation());
    EXPECT_NEAR(coords[i][0].get<double>(), g.longitude, 1e-9);
    EXPECT_NEAR(coords[i][1].get<double>(), g.latitude, 1e-9);
    EXPECT_NEAR(coords[i][2].get<double>(), g.altitude, 1e-4);
    // Short decimals (9 places for degrees, 4 for metres), not 17-digit binary residue.
    EXPECT_LE(coords[i][0].dump().size(), 13u) << coords[i][0].dump();
    EXPECT_LE(coords[i][1].dump().size(), 13u) << coords[i][1].dump();
    EXPECT_LE(coords[i][2].dump().size(), 9u) << coords[i][2].dump();
  }
  // 1500 m east is ~0.0205° of longitude at 49°N (111.32 km · cos 49° per degree).
  EXPECT_NEAR(coords[2][0].get<double>() - 8.4, 1500.0 / (111320.0 * std::cos(49.0 * std::numbers::pi / 180)), 2e-4);

  write_trajectory_geojson(dir / "one.geojson", {at(0, 0, 0)}, frame);
  EXPECT_EQ(read_json(dir / "one.geojson")["features"][0]["geometry"]["type"], "Point");
  write_trajectory_geojson(dir / "none.geojson", {}, frame);
  EXPECT_TRUE(read_json(dir / "none.geojson")["features"][0]["geometry"].is_null());
}

TEST(GeorefJson, OriginCrsAndFirstPose) {
  TempDir dir;
  const EnuFrame frame({-33.87, 151.21, 40.0});
  const Eigen::Isometry3d first = at(1.5, -2.0, 0.3, 0.7);
  write_georef_json(dir / "georef.json", frame, first);
  const auto j = read_json(dir / "georef.json");
  EXPECT_DOUBLE_EQ(j["map_origin"]["latitude"].get<double>(), -33.87);
  EXPECT_DOUBLE_EQ(j["map_origin"]["longitude"].get<double>(), 151.21);
  EXPECT_DOUBLE_EQ(j["map_origin"]["height"].get<double>(), 40.0);
  EXPECT_EQ(j["datum"], "WGS84 ellipsoid");
  EXPECT_EQ(j["map_frame"]["kind"], "enu");
  EXPECT_EQ(j["utm"]["epsg"], 32756);
  EXPECT_EQ(j["utm"]["zone"], 56);
  EXPECT_EQ(j["utm"]["hemisphere"], "S");
  EXPECT_EQ(j["ecef"]["epsg"], 4978);
  ASSERT_EQ(j["T_map_first"].size(), 4u);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      EXPECT_DOUBLE_EQ(j["T_map_first"][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>(),
                       first.matrix()(r, c));
  write_georef_json(dir / "polar.json", EnuFrame({86.0, 0.0, 0.0}), first);
  EXPECT_TRUE(read_json(dir / "polar.json")["utm"].is_null());
}
