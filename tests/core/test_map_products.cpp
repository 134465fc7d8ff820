#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include "core/io/cloud_io.hpp"
#include "core/io/ply_double.hpp"
#include "core/map/georeferenced_export.hpp"
#include "core/map/map_products.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;
namespace fs = std::filesystem;

namespace {

// A keyframe whose cloud is a 2 m × 2 m patch of wall 5.05 m ahead, points every 5 cm (40 × 40).
KeyframeConstPtr wall_keyframe(std::uint64_t id) {
  auto cloud = std::make_shared<PointCloud>();
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 40; ++k) {
      cloud->points.emplace_back(5.05f, 0.025f + 0.05f * static_cast<float>(i), 0.025f + 0.05f * static_cast<float>(k));
      cloud->intensity.push_back(static_cast<float>(i));
    }
  auto kf = std::make_shared<Keyframe>();
  kf->id = id;
  kf->cloud = cloud;
  return kf;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << x, y, z;
  return T;
}

bool has_product(const MapProductsReport& r, const std::string& name) {
  for (const auto& p : r.products)
    if (p.file.filename() == name) return true;
  return false;
}

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST(MapProducts, WithoutAFrameOnlyTheMapFrameProducts) {
  TempDir dir;
  MapConfig config;  // 0.1 m voxels: the 5 cm grid gives 20 × 20 voxels per keyframe
  const auto input = map_products_input({wall_keyframe(0), wall_keyframe(1)}, {at(0, 0, 0), at(0, 10, 0)});
  const MapProductsReport r = write_map_products(dir.path(), input, config);
  EXPECT_EQ(r.keyframes, 2u);
  EXPECT_EQ(r.map_points, 800u);
  for (const char* f : {"map.pcd", "map.ply", "map.bt"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_TRUE(has_product(r, f)) << f;
  }
  for (const char* f : {"map_enu.pcd", "map_utm.pcd", "map_ecef.ply", "trajectory.geojson", "georef.json"})
    EXPECT_FALSE(fs::exists(dir / f)) << f;
  EXPECT_EQ(read_pcd(dir / "map.pcd")->size(), 800u);
  const auto ply = read_ply_double(dir / "map.ply");
  ASSERT_EQ(ply.cloud.size(), 800u);
  EXPECT_NEAR(ply.cloud.points[0].x(), 5.05, 1e-6);  // voxel centroid of the first point's voxel
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary((dir / "map.bt").string()));
  ASSERT_NE(tree.search(5.1, 10.5, 0.5), nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(tree.search(5.1, 10.5, 0.5)));  // the second keyframe's wall
  EXPECT_GT(r.octree_leaves, 0u);
  const auto j = nlohmann::json::parse(map_products_json(r));
  EXPECT_EQ(j["map_points"], 800);
  EXPECT_EQ(j["products"].size(), 3u);

  TempDir other;
  config.write_octomap = false;
  const MapProductsReport no_bt = write_map_products(other.path(), input, config);
  EXPECT_FALSE(fs::exists(other / "map.bt"));
  EXPECT_EQ(no_bt.products.size(), 2u);
}

TEST(MapProducts, WithAFrameTheGeoreferencedProductsAgree) {
  TempDir dir;
  MapConfig config;
  const EnuFrame frame({49.0, 8.4, 110.0});
  std::vector<Eigen::Isometry3d> scans;
  for (int i = 0; i <= 20; ++i) scans.push_back(at(0, 0.5 * i, 0));
  const auto input = map_products_input({wall_keyframe(0), wall_keyframe(1)}, {at(0, 0, 0), at(0, 10, 0)}, scans,
                                        frame);
  const MapProductsReport r = write_map_products(dir.path(), input, config);
  for (const char* f : {"map.pcd", "map.ply", "map.bt", "map_enu.pcd", "map_enu.pcd.json", "map_enu.ply",
                        "map_utm.pcd", "map_utm.pcd.json", "map_utm.ply", "map_utm.las", "map_ecef.pcd", "map_ecef.pcd.json",
                        "map_ecef.ply", "trajectory.geojson", "georef.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(r.notes.empty());
  // Every georeferenced cloud is the map-frame cloud moved to its CRS.
  const auto map = read_ply_double(dir / "map.ply").cloud;
  for (const CrsKind kind : {CrsKind::kEnu, CrsKind::kUtm, CrsKind::kEcef}) {
    const std::string name(to_string(kind));
    const CrsTransform t(frame, kind);
    const auto pcd = read_georeferenced_pcd(dir / ("map_" + name + ".pcd")).cloud;
    const auto ply = read_ply_double(dir / ("map_" + name + ".ply")).cloud;
    ASSERT_EQ(pcd.size(), map.size());
    ASSERT_EQ(ply.size(), map.size());
    for (std::size_t i = 0; i < map.size(); ++i) {
      EXPECT_LT((t.to_enu(pcd.points[i]) - map.points[i]).norm(), 1e-3) << name;
      EXPECT_LT((t.to_enu(ply.points[i]) - map.points[i]).norm(), 1e-6) << name;
    }
  }
  const auto geo = read_json(dir / "trajectory.geojson");
  EXPECT_EQ(geo["features"][0]["geometry"]["coordinates"].size(), scans.size());
  EXPECT_EQ(read_json(dir / "georef.json")["utm"]["epsg"], 32632);
  EXPECT_EQ(read_json(dir / "map_utm.pcd.json")["crs"]["epsg"], 32632);
}

TEST(MapProducts, LargeExtentsKeepEveryVoxelAndTheOctreeSaysWhatItSkipped) {
  // Keyframes 20 km apart at 0.1 m: 200 000 voxels a side, 4·10^10 over the plane, past any int32
  // flattened index (PCL's VoxelGrid refuses or overflows there). Each wall is 400 voxels, wherever it is.
  TempDir dir;
  MapConfig config;
  const EnuFrame frame({49.0, 8.4, 110.0});
  const auto input = map_products_input({wall_keyframe(0), wall_keyframe(1)}, {at(-10000, -50, 3), at(10000, 50, -3)},
                                        {}, frame);
  const MapProductsReport r = write_map_products(dir.path(), input, config);
  EXPECT_EQ(r.map_points, 800u);
  const auto map = read_ply_double(dir / "map.ply").cloud;
  ASSERT_EQ(map.size(), 800u);
  EXPECT_NEAR(map.points.front().x(), -10000 + 5.05, 1e-6);
  EXPECT_NEAR(map.points.back().x(), 10000 + 5.05, 1e-6);
  // 10 km from the offset, float32 rounds by at most half an ulp at 8–16 km: 0.5 mm.
  const auto sidecar = read_json(dir / "map_utm.pcd.json");
  EXPECT_LE(sidecar["max_rounding_m"].get<double>(), 0.49e-3);
  const CrsTransform utm(frame, CrsKind::kUtm);
  const auto back = read_georeferenced_pcd(dir / "map_utm.pcd").cloud;
  for (std::size_t i = 0; i < map.size(); ++i) EXPECT_LT((utm.to_enu(back.points[i]) - map.points[i]).norm(), 1e-3);
  // Both keyframes are beyond the octree's ±6.5 km: skipped and said so, not a crash or a flood of warnings.
  EXPECT_EQ(r.octree.skipped_keyframes, 2u);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("octree"), std::string::npos);
  EXPECT_FALSE(has_product(r, "trajectory.geojson"));  // no scan poses given
}
