// LAS exports read back by an independent reader (loaders.gl's LAS loader, tools/bags/read_las.mjs): a 1 km map in
// UTM, every point within 1 mm of the source, the header's counts and extents, the CRS's WKT.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "core/map/georeferenced_export.hpp"
#include "core/temp_dir.hpp"

using namespace artslam;

namespace {

nlohmann::json read_with_loaders_gl(const std::filesystem::path& las, const std::filesystem::path& json) {
  const std::string command = ARTSLAM_NODE " " ARTSLAM_SOURCE_DIR "/tools/bags/read_las.mjs '" + las.string() + "' > '" +
                              json.string() + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(json);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(LasExport, AUtmMapIsReadBackExactlyByAnIndependentReader) {
  artslam::test::TempDir dir;
  const GeoPoint origin{45.4642, 9.19, 122.0};
  MapCloud enu;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xy(-500, 500), z(-5, 20), i01(0, 1);
  for (int i = 0; i < 100000; ++i) {
    enu.points.emplace_back(xy(rng), xy(rng), z(rng));
    enu.intensity.push_back(static_cast<float>(i01(rng)));
  }
  const CrsCloud utm = convert_map_cloud(enu, CrsTransform(EnuFrame(origin), CrsKind::kUtm));
  const auto file = dir.path() / "map_utm.las";
  const ExportedCloud written = write_georeferenced_las(file, utm);
  EXPECT_EQ(written.points, enu.size());
  EXPECT_LE(written.max_rounding_m, 0.0005 + 1e-9);

  const auto j = read_with_loaders_gl(file, dir.path() / "read.json");
  const auto& h = j["header"];
  EXPECT_EQ(h["version"], "1.4");
  EXPECT_EQ(h["format"], 6);
  EXPECT_EQ(h["record_length"], 30);
  EXPECT_EQ(h["count"], enu.size());
  EXPECT_EQ(h["global_encoding"], 16);  // the CRS is WKT
  for (int a = 0; a < 3; ++a) EXPECT_EQ(h["offset"][a].get<double>(), written.offset[a]);
  const std::string wkt = j["wkt"];
  EXPECT_NE(wkt.find("WGS 84 / UTM zone 32N"), std::string::npos) << wkt;
  EXPECT_NE(wkt.find("AUTHORITY[\"EPSG\",\"32632\"]"), std::string::npos) << wkt;

  const auto& p = j["positions"];
  ASSERT_EQ(p.size(), 3 * enu.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  double worst = 0, worst_intensity = 0;
  for (std::size_t i = 0; i < enu.size(); ++i) {
    const Eigen::Vector3d q(p[3 * i].get<double>(), p[3 * i + 1].get<double>(), p[3 * i + 2].get<double>());
    worst = std::max(worst, (q - utm.cloud.points[i]).cwiseAbs().maxCoeff());
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
    worst_intensity = std::max(worst_intensity, std::abs(j["intensity"][i].get<double>() / 65535.0 - enu.intensity[i]));
  }
  std::printf("loaders.gl read %zu points: worst coordinate %.6f m from the source, intensity %.2g\n", enu.size(), worst,
              worst_intensity);
  EXPECT_LE(worst, 0.001);
  EXPECT_LE(worst_intensity, 1e-4);
  // The header's extents are the points' (PDAL-style: min/max of what is stored).
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(h["mins"][a].get<double>(), lo[a], 1e-6);
    EXPECT_NEAR(h["maxs"][a].get<double>(), hi[a], 1e-6);
  }
}
