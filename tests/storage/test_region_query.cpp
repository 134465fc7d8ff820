#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <tuple>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::GeoPoint;
using artslam::PointCloud;
using artslam::storage::BBox;
using artslam::storage::BBoxWgs84;
using artslam::storage::KeyframeRecord;
using artslam::storage::KeyframeSummary;
using artslam::storage::MapStore;
using artslam::storage::PointsOptions;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

// The eight corners of a cube of half-edge `h`, intensity = corner index.
std::shared_ptr<PointCloud> cube(double h) {
  auto c = std::make_shared<PointCloud>();
  for (int i = 0; i < 8; ++i) {
    c->points.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
    c->intensity.push_back(static_cast<float>(i));
  }
  return c;
}

// A grid of points every `step` metres over [x0, x1) × [y0, y1) at height 0.5, offset by half a step.
std::shared_ptr<PointCloud> grid(double x0, double x1, double y0, double y1, double step) {
  auto c = std::make_shared<PointCloud>();
  for (double x = x0 + step / 2; x < x1; x += step)
    for (double y = y0 + step / 2; y < y1; y += step) {
      c->points.emplace_back(x, y, 0.5);
      c->intensity.push_back(1.f);
    }
  return c;
}

std::vector<std::pair<std::int64_t, std::uint64_t>> ids(const std::vector<KeyframeSummary>& list) {
  std::vector<std::pair<std::int64_t, std::uint64_t>> out;
  for (const auto& k : list) out.emplace_back(k.session_id, k.id);
  return out;
}

struct Fixture : artslam::test::EngineStore {
  artslam::storage::MapId map = 0;
  artslam::storage::SessionId a = 0, b = 0;
  explicit Fixture(artslam::test::Engine engine) : EngineStore(engine) {
    map = store.create_map("m", GeoPoint{45.478, 9.227, 130.0}).id;
    a = store.create_session(map, session_named("a")).id;
    b = store.create_session(map, session_named("b")).id;
  }
};

}  // namespace

ARTSLAM_STORE_SUITE(RegionQuery);

TEST_P(RegionQuery, KnownAnswersOnCubes) {
  Fixture f(GetParam());
  // Cubes of half-edge 1 at x = 0 (turned 45°: its box grows to ±√2), 10 and 20.
  f.store.put_keyframes(f.a, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, M_PI / 4), cube(1.0)),
                                         keyframe_record(1, pose_xyz_yaw(10, 0, 0, 0), cube(1.0)),
                                         keyframe_record(2, pose_xyz_yaw(20, 0, 0, 0), cube(1.0))});
  using V = std::vector<std::pair<std::int64_t, std::uint64_t>>;
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xy(9, -0.5, 9.5, 0.5))), (V{{f.a, 1}}));
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xy(1.2, -0.1, 1.3, 0.1))), (V{{f.a, 0}})) << "the turned cube's box";
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xy(1.5, -5, 8.9, 5))), V{});
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xy(-100, -100, 100, 100))), (V{{f.a, 0}, {f.a, 1}, {f.a, 2}}));
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox{})), (V{{f.a, 0}, {f.a, 1}, {f.a, 2}})) << "the default box is everything";
  EXPECT_EQ(f.store.points_in_box(f.map, BBox{}).cloud.size(), 24u);
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xyz(-100, -100, 2, 100, 100, 3))), V{}) << "above the cubes";
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, BBox::xyz(9.5, -1, 0.9, 30, 1, 3))), (V{{f.a, 1}, {f.a, 2}}));
  EXPECT_EQ(failure_of([&] { f.store.keyframes_in_box(f.map, BBox::xy(5, 0, 1, 1)); }).code, StoreErrc::kInvalid);
  EXPECT_EQ(failure_of([&] { f.store.keyframes_in_box(4242, BBox::xy(0, 0, 1, 1)); }).code, StoreErrc::kNotFound);
}

TEST_P(RegionQuery, ExactlyTheKeyframesWhoseBoundsIntersectAcrossSessions) {
  Fixture f(GetParam());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-500, 500), yaw(-M_PI, M_PI), size(1, 60);
  std::vector<KeyframeRecord> in_a_batch, in_b_batch;
  for (std::uint64_t i = 0; i < 300; ++i) {
    const auto cloud = random_cloud(20, i, size(rng));
    (i % 2 ? in_b_batch : in_a_batch).push_back(keyframe_record(i / 2, pose_xyz_yaw(pos(rng), pos(rng), 0, yaw(rng)), cloud));
  }
  f.store.put_keyframes(f.a, in_a_batch);
  f.store.put_keyframes(f.b, in_b_batch);
  std::vector<KeyframeSummary> all = f.store.list_keyframes(f.a), in_b = f.store.list_keyframes(f.b);
  all.insert(all.end(), in_b.begin(), in_b.end());
  ASSERT_EQ(all.size(), 300u);
  std::size_t nonempty = 0;
  for (int q = 0; q < 200; ++q) {
    const double x = pos(rng), y = pos(rng), w = size(rng) * 2, h = size(rng) * 2;
    const BBox box = BBox::xy(x, y, x + w, y + h);
    std::vector<std::pair<std::int64_t, std::uint64_t>> expected;
    for (const auto& k : all)
      if (k.bounds.intersects(box)) expected.emplace_back(k.session_id, k.id);
    std::sort(expected.begin(), expected.end());
    ASSERT_EQ(ids(f.store.keyframes_in_box(f.map, box)), expected) << "query " << q;
    std::vector<std::pair<std::int64_t, std::uint64_t>> only_b;
    for (const auto& e : expected)
      if (e.first == f.b) only_b.push_back(e);
    ASSERT_EQ(ids(f.store.keyframes_in_box(f.map, box, f.b)), only_b);
    nonempty += !expected.empty();
  }
  EXPECT_GT(nonempty, 50u) << "the test should have hits to compare";
}

TEST_P(RegionQuery, MapsDoNotSeeEachOther) {
  Fixture f(GetParam());
  const auto other = f.store.create_map("other");
  const auto s = f.store.create_session(other.id, session_named("s"));
  f.store.put_keyframes(f.a, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), cube(1))});
  f.store.put_keyframes(s.id, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), cube(1))});
  const auto hits = f.store.keyframes_in_box(other.id, BBox::xy(-5, -5, 5, 5));
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].session_id, s.id);
}

TEST_P(RegionQuery, MergedPointsAreCroppedAcrossSessions) {
  Fixture f(GetParam());
  // Session a: a 1 m grid over [0, 20) × [0, 10) in a keyframe at the origin; session b: the same grid in
  // its sensor frame, at x = 20 in the map.
  f.store.put_keyframes(f.a, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), grid(0, 20, 0, 10, 1.0))});
  f.store.put_keyframes(f.b, std::vector{keyframe_record(0, pose_xyz_yaw(20, 0, 0, 0), grid(0, 20, 0, 10, 1.0))});
  // x in [15, 25], y in [2, 5]: 5 columns from a, 5 from b, 3 rows.
  const auto points = f.store.points_in_box(f.map, BBox::xy(15, 2, 25, 5));
  EXPECT_EQ(points.keyframes, 2u);
  EXPECT_EQ(points.points_read, 400u);
  ASSERT_EQ(points.cloud.size(), 30u);
  ASSERT_EQ(points.cloud.intensity.size(), 30u);
  std::set<std::pair<int, int>> cells;
  for (const auto& p : points.cloud.points) {
    EXPECT_TRUE(p.x() >= 15 && p.x() <= 25 && p.y() >= 2 && p.y() <= 5);
    cells.emplace(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
  }
  EXPECT_EQ(cells.size(), 30u) << "each grid point once, in the map frame";
  PointsOptions only_b;
  only_b.session = f.b;
  EXPECT_EQ(f.store.points_in_box(f.map, BBox::xy(15, 2, 25, 5), only_b).cloud.size(), 15u);
}

TEST_P(RegionQuery, VoxelDownsamplingKeepsOnePointPerOccupiedVoxel) {
  Fixture f(GetParam());
  f.store.put_keyframes(f.a, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), grid(0, 20, 0, 10, 0.25))});
  f.store.put_keyframes(f.b, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), grid(0, 20, 0, 10, 0.25))});
  PointsOptions options;
  options.voxel = 2.0;
  const auto points = f.store.points_in_box(f.map, BBox::xy(4, 4, 12, 8), options);
  // [4, 12] × [4, 8] covers voxels x 2..5 and y 2..3 (points on 0.125 + k/4, so none on a voxel edge).
  EXPECT_EQ(points.cloud.size(), 8u);
  for (const auto& p : points.cloud.points) {
    const double cx = (std::floor(p.x() / 2.0) + 0.5) * 2.0, cy = (std::floor(p.y() / 2.0) + 0.5) * 2.0;
    EXPECT_NEAR(p.x(), cx, 1e-4) << "centroid of a full voxel";
    EXPECT_NEAR(p.y(), cy, 1e-4);
  }
}

TEST_P(RegionQuery, Wgs84BoxGivesTheSameAsTheEquivalentEnuBox) {
  Fixture f(GetParam());
  const GeoPoint origin = *f.store.get_map(f.map).origin;
  const artslam::EnuFrame frame(origin);
  // Keyframes of 1 m grids every 30 m over a 600 m square, the clouds 10 m wide.
  std::vector<KeyframeRecord> batch;
  for (int i = -10; i < 10; ++i)
    for (int j = -10; j < 10; ++j)
      batch.push_back(keyframe_record(batch.size(), pose_xyz_yaw(30.0 * i, 30.0 * j, 0, 0), grid(-5, 5, -5, 5, 1.0)));
  f.store.put_keyframes(f.a, batch);
  // An ENU box whose edges lie in the gaps between clouds (the edges of a lon/lat box are a few cm off
  // the ENU ones), and the lon/lat box of its corners.
  const BBox enu = BBox::xy(-127.5, 42.5, 172.5, 222.5);
  BBoxWgs84 geo{180, 90, -180, -90};
  for (int c = 0; c < 4; ++c) {
    const GeoPoint p = frame.to_geodetic(
        Eigen::Vector3d(c & 1 ? enu.max.x() : enu.min.x(), c & 2 ? enu.max.y() : enu.min.y(), 0));
    geo.west = std::min(geo.west, p.longitude), geo.east = std::max(geo.east, p.longitude);
    geo.south = std::min(geo.south, p.latitude), geo.north = std::max(geo.north, p.latitude);
  }
  const auto from_enu = ids(f.store.keyframes_in_box(f.map, enu));
  EXPECT_EQ(from_enu.size(), 10u * 6u);
  EXPECT_EQ(ids(f.store.keyframes_in_box(f.map, geo)), from_enu);
  const auto enu_points = f.store.points_in_box(f.map, enu);
  const auto geo_points = f.store.points_in_box(f.map, geo);
  EXPECT_EQ(enu_points.cloud.size(), 60u * 100u);
  EXPECT_EQ(geo_points.cloud.size(), enu_points.cloud.size());

  const auto bare = f.store.create_map("no origin");
  const auto refused = failure_of([&] { f.store.keyframes_in_box(bare.id, geo); });
  EXPECT_EQ(refused.code, StoreErrc::kConflict);
  EXPECT_NE(refused.message.find("no geodetic origin"), std::string::npos);
  EXPECT_EQ(failure_of([&] { f.store.keyframes_in_box(f.map, BBoxWgs84{9.3, 45, 9.2, 46}); }).code, StoreErrc::kInvalid);
}
