// LAS exports read back by an independent reader (loaders.gl's LAS loader, tools/bags/read_las.mjs): a 1 km map in
// UTM, every point within 1 mm of the source, the header's counts and extents, the CRS's WKT.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <tuple>
#include <cstdio>
#include <cmath>
#include <iterator>
#include "core/io/cloud_io.hpp"

#include "core/map/georeferenced_export.hpp"
#include "core/temp_dir.hpp"
#include "storage/las_export.hpp"
#include "storage/tile_export.hpp"
#include "storage/sqlite_map_store.hpp"

using namespace artslam;

namespace {

nlohmann::json read_with_loaders_gl(const std::filesystem::path& las, const std::filesystem::path& json) {
  const std::string command = ARTSLAM_NODE " " ARTSLAM_SOURCE_DIR "/tools/bags/read_las.mjs '" + las.string() + "' > '" +
                              json.string() + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  std::ifstream in(json);
  return nlohmann::json::parse(in);
}

// Two done sessions of `map`, six keyframes each 30 m apart, 3000 random points a keyframe.
std::vector<artslam::storage::SessionId> two_sessions(artslam::storage::MapStore& store, artslam::storage::MapId map) {
  using namespace artslam::storage;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-20.f, 20.f), i01(0.f, 1.f);
  std::vector<SessionId> sessions;
  for (int s = 0; s < 2; ++s) {
    SessionSpec spec;
    spec.name = "drive" + std::to_string(s);
    const SessionId id = store.create_session(map, spec).id;
    sessions.push_back(id);
    store.transition(id, SessionState::kProcessing);
    ResultBatch batch;
    for (int k = 0; k < 6; ++k) {
      auto cloud = std::make_shared<PointCloud>();
      for (int i = 0; i < 3000; ++i) cloud->points.emplace_back(u(rng), u(rng), u(rng) / 4), cloud->intensity.push_back(i01(rng));
      auto kf = std::make_shared<Keyframe>();
      kf->id = static_cast<std::uint64_t>(k);
      kf->scan_seq = static_cast<std::uint64_t>(10 * k);
      kf->stamp = 100.0 * s + 1.5 * k;
      kf->odom = Eigen::Isometry3d(Eigen::Translation3d(30.0 * k, 10.0 * s, 0));
      kf->cloud = cloud;
      KeyframeRecord r;
      r.keyframe = kf;
      r.optimized = kf->odom;
      batch.keyframes.push_back(r);
    }
    store.put_results(id, batch);
    store.transition(id, SessionState::kDone);
  }
  return sessions;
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

// The store's streaming LAS export of a region is the region query: the same points (within 1 mm, in the same
// order), each with its session as point source id and its keyframe's scan stamp as GPS time.
TEST(LasExport, AStreamedRegionExportFromTheStoreIsTheRegionQuery) {
  using namespace artslam::storage;
  artslam::test::TempDir dir;
  SqliteMapStore store(dir.path() / "maps.db");
  const GeoPoint origin{45.4642, 9.19, 122.0};
  const MapId map = store.create_map("town", origin).id;
  const std::vector<SessionId> sessions = two_sessions(store, map);
  const BBox box = BBox::xyz(10, -15, -3, 120, 25, 3);
  const auto file = dir.path() / "region.las";
  const LasExportReport r = export_las(store, map, box, CrsKind::kUtm, std::nullopt, file);
  const RegionPoints region = store.points_in_box(map, box);
  ASSERT_GT(region.cloud.size(), 1000u);
  EXPECT_EQ(r.points, region.cloud.size());
  EXPECT_EQ(r.keyframes, region.keyframes);
  EXPECT_LE(r.max_rounding_m, 0.0005 + 1e-9);
  const CrsTransform utm(EnuFrame(origin), CrsKind::kUtm);
  const auto j = read_with_loaders_gl(file, dir.path() / "region.json");
  ASSERT_EQ(j["header"]["count"], region.cloud.size());
  const auto& p = j["positions"];
  double worst = 0;
  for (std::size_t i = 0; i < region.cloud.size(); ++i) {
    const Eigen::Vector3d want = utm.from_enu(region.cloud.points[i].cast<double>());
    const Eigen::Vector3d got(p[3 * i].get<double>(), p[3 * i + 1].get<double>(), p[3 * i + 2].get<double>());
    worst = std::max(worst, (got - want).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 0.001);
  // Sessions and times: every point's source is one of the two sessions, its time one of that session's stamps.
  std::set<std::pair<std::uint64_t, double>> seen;
  for (std::size_t i = 0; i < region.cloud.size(); ++i)
    seen.insert({j["point_source_id"][i].get<std::uint64_t>(), j["gps_time"][i].get<double>()});
  for (const auto& [source, time] : seen) {
    ASSERT_TRUE(source == static_cast<std::uint64_t>(sessions[0]) || source == static_cast<std::uint64_t>(sessions[1]));
    const int s = source == static_cast<std::uint64_t>(sessions[0]) ? 0 : 1;
    const double k = (time - 100.0 * s) / 1.5;
    EXPECT_NEAR(k, std::round(k), 1e-9) << "time " << time << " of session " << source;
  }
  EXPECT_GE(seen.size(), 4u);
  std::printf("region export: %zu points from %zu keyframes, worst %.6f m from the region query, %zu (session, scan) "
              "pairs\n", r.points, r.keyframes, worst, seen.size());
}

// Tiles for Autoware's point cloud map loader: every point of the region in exactly one tile, inside its square, the
// metadata naming each file with its tile origin, the projector the map frame's (LocalCartesian at the map origin).
TEST(TileExport, TheTilesTogetherAreTheRegionQueryEachInItsSquare) {
  using namespace artslam::storage;
  artslam::test::TempDir dir;
  SqliteMapStore store(dir.path() / "maps.db");
  const GeoPoint origin{45.4642, 9.19, 122.0};
  const MapId map = store.create_map("town", origin).id;
  two_sessions(store, map);
  const BBox box = BBox::xyz(10, -15, -3, 120, 25, 3);
  const TileExportReport r = export_tiles(store, map, box, 20.0, std::nullopt, "pcd", dir.path() / "tiles");
  const RegionPoints region = store.points_in_box(map, box);
  EXPECT_EQ(r.points, region.cloud.size());
  ASSERT_GE(r.tiles, 6u);
  // The metadata: the resolutions, then one line per file with its origin.
  std::ifstream meta(dir.path() / "tiles" / "pointcloud_map_metadata.yaml");
  std::string line;
  std::getline(meta, line);
  EXPECT_EQ(line, "x_resolution: 20");
  std::getline(meta, line);
  EXPECT_EQ(line, "y_resolution: 20");
  std::size_t files = 0, points = 0;
  std::multiset<std::tuple<float, float, float>> from_tiles, from_region;
  while (std::getline(meta, line)) {
    const auto colon = line.find(": [");
    ASSERT_NE(colon, std::string::npos) << line;
    const std::string name = line.substr(0, colon);
    double x0 = 0, y0 = 0;
    ASSERT_EQ(std::sscanf(line.c_str() + colon + 3, "%lf, %lf]", &x0, &y0), 2) << line;
    EXPECT_EQ(std::fmod(x0, 20.0), 0.0);
    const auto tile = read_pcd(dir.path() / "tiles" / name);
    for (const auto& p : tile->points) {
      EXPECT_GE(p.x(), x0 - 1e-3);
      EXPECT_LT(p.x(), x0 + 20.0 + 1e-3);
      EXPECT_GE(p.y(), y0 - 1e-3);
      EXPECT_LT(p.y(), y0 + 20.0 + 1e-3);
      from_tiles.insert({p.x(), p.y(), p.z()});
    }
    points += tile->size();
    ++files;
  }
  EXPECT_EQ(files, r.tiles);
  EXPECT_EQ(points, region.cloud.size());
  for (const auto& p : region.cloud.points) from_region.insert({p.x(), p.y(), p.z()});
  EXPECT_TRUE(from_tiles == from_region) << "the tiles hold the region query's points";
  std::ifstream projector(dir.path() / "tiles" / "map_projector_info.yaml");
  const std::string info((std::istreambuf_iterator<char>(projector)), std::istreambuf_iterator<char>());
  EXPECT_NE(info.find("projector_type: LocalCartesian"), std::string::npos) << info;
  EXPECT_NE(info.find("latitude: 45.4642"), std::string::npos) << info;
  std::printf("%zu tiles, %zu points, %zu keyframe reads\n", r.tiles, r.points, r.keyframes_read);
}
