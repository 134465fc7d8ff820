#include <gtest/gtest.h>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

// What a map viewer asks of a map beyond region queries: how many keyframes and the box they span (from the
// R*Tree, following re-optimised poses), and the loop closures with their keyframes' positions.

using artslam::storage::EdgeType;
using artslam::storage::KeyframePose;
using artslam::storage::MapStore;
using artslam::storage::SqliteMapStore;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

// The exact box around every keyframe of `sessions`.
artslam::storage::BBox exact_box(const MapStore& store, std::initializer_list<artslam::storage::SessionId> sessions) {
  artslam::storage::BBox box{Eigen::Vector3d::Constant(1e300), Eigen::Vector3d::Constant(-1e300)};
  for (const auto s : sessions)
    for (const auto& k : store.list_keyframes(s)) box.min = box.min.cwiseMin(k.bounds.min), box.max = box.max.cwiseMax(k.bounds.max);
  return box;
}

void expect_holds_tightly(const artslam::storage::BBox& outer, const artslam::storage::BBox& inner) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(outer.min[a], inner.min[a]) << a;
    EXPECT_GE(outer.max[a], inner.max[a]) << a;
    EXPECT_NEAR(outer.min[a], inner.min[a], 1e-3) << a;  // float32 bounds rounded outwards
    EXPECT_NEAR(outer.max[a], inner.max[a], 1e-3) << a;
  }
}

}  // namespace

ARTSLAM_STORE_SUITE(LoopEdges);
ARTSLAM_STORE_SUITE(MapExtent);

TEST_P(MapExtent, CountsEveryKeyframeAndSpansTheirBoundsFollowingNewPoses) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto map = store.create_map("m");
  const auto other = store.create_map("other");
  EXPECT_EQ(store.map_extent(map.id).keyframes, 0u);
  EXPECT_FALSE(store.map_extent(map.id).bounds);

  const auto a = store.create_session(map.id, session_named("a")).id;
  const auto b = store.create_session(map.id, session_named("b")).id;
  const auto c = store.create_session(other.id, session_named("c")).id;
  for (std::uint64_t i = 0; i < 4; ++i) {
    store.put_keyframes(a, std::vector{keyframe_record(i, pose_xyz_yaw(30.0 * i, 5, 0, 0.2 * i), random_cloud(200, i, 10))});
    store.put_keyframes(b, std::vector{keyframe_record(i, pose_xyz_yaw(-20, 40.0 * i, 2, 0), random_cloud(200, 9 + i, 10))});
    store.put_keyframes(c, std::vector{keyframe_record(i, pose_xyz_yaw(1e4, 1e4, 0, 0), random_cloud(200, i, 10))});
  }
  auto extent = store.map_extent(map.id);
  EXPECT_EQ(extent.keyframes, 8u);
  ASSERT_TRUE(extent.bounds);
  expect_holds_tightly(*extent.bounds, exact_box(store, {a, b}));
  EXPECT_LT(extent.bounds->max.x(), 200);  // the other map's keyframes at 10 km are not in it

  // The back end moves a keyframe 500 m away: the box follows, as region queries do.
  store.update_optimized_poses(a, std::vector{KeyframePose{3, pose_xyz_yaw(500, 5, 0, 0)}});
  extent = store.map_extent(map.id);
  expect_holds_tightly(*extent.bounds, exact_box(store, {a, b}));
  EXPECT_GT(extent.bounds->max.x(), 500);
  EXPECT_EQ(failure_of([&] { store.map_extent(99); }).code, StoreErrc::kNotFound);
}

TEST_P(LoopEdges, ListLoopsOfAMapOrASessionWithTheirKeyframesPositions) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto map = store.create_map("m");
  const auto a = store.create_session(map.id, session_named("a")).id;
  const auto b = store.create_session(map.id, session_named("b")).id;
  const auto c = store.create_session(store.create_map("other").id, session_named("c")).id;
  for (const auto s : {a, b, c})
    for (std::uint64_t i = 0; i < 6; ++i)
      store.put_keyframes(s, std::vector{keyframe_record(i, pose_xyz_yaw(10.0 * i, static_cast<double>(s), 0, 0),
                                                        random_cloud(50, i, 5))});
  using artslam::storage::relative_edge;
  const auto I = artslam::Matrix6d::Identity();
  for (const auto s : {a, b, c}) {
    store.put_edges(s, std::vector{relative_edge(EdgeType::kOdometry, 0, 1, pose_xyz_yaw(10, 0, 0, 0), I),
                                   relative_edge(EdgeType::kLoop, 5, 0, pose_xyz_yaw(0, 0, 0, 0), I, 0.04)});
  }
  store.put_edges(a, std::vector{relative_edge(EdgeType::kLoop, 4, 1, pose_xyz_yaw(0, 0, 0, 0), I)});

  const auto all = store.loop_edges(map.id);
  ASSERT_EQ(all.size(), 3u);  // a's two, b's one; not the odometry edges, not the other map's loop
  EXPECT_EQ(all[0].session_id, a);
  EXPECT_EQ(all[0].from, 5u);
  EXPECT_EQ(all[0].to, 0u);
  EXPECT_EQ(all[0].from_scan, 50u);  // keyframe_record: scan_seq = 10 · id
  EXPECT_EQ(all[0].to_scan, 0u);
  EXPECT_TRUE(all[0].from_position.isApprox(Eigen::Vector3d(50, static_cast<double>(a), 0)));
  ASSERT_TRUE(all[0].fitness);
  EXPECT_DOUBLE_EQ(*all[0].fitness, 0.04);
  EXPECT_EQ(all[1].from, 4u);
  EXPECT_FALSE(all[1].fitness);
  EXPECT_EQ(all[2].session_id, b);

  const auto only_b = store.loop_edges(map.id, b);
  ASSERT_EQ(only_b.size(), 1u);
  EXPECT_EQ(only_b[0].session_id, b);
  EXPECT_TRUE(store.loop_edges(map.id, c).empty());  // a session of another map

  // Positions are the optimised ones, as /keyframes gives them.
  store.update_optimized_poses(a, std::vector{KeyframePose{5, pose_xyz_yaw(7, 8, 9, 0)}});
  EXPECT_TRUE(store.loop_edges(map.id, a)[0].from_position.isApprox(Eigen::Vector3d(7, 8, 9)));
  EXPECT_EQ(failure_of([&] { store.loop_edges(99); }).code, StoreErrc::kNotFound);
}
