// Many drives, one map (issue 17; schema v5): priors, placements and cross-session loop edges, on both engines.
#include <gtest/gtest.h>

#include "storage/copy_store.hpp"
#include "store_helpers.hpp"

using namespace artslam;
using namespace artslam::storage;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;

namespace {

// A session of `map` with `n` keyframes 5 m apart along x, from x0.
SessionId session_with_keyframes(MapStore& store, MapId map, const std::string& name, int n, double x0) {
  const SessionId s = store.create_session(map, session_named(name)).id;
  ResultBatch batch;
  for (int i = 0; i < n; ++i)
    batch.keyframes.push_back(keyframe_record(static_cast<std::uint64_t>(i), pose_xyz_yaw(x0 + 5.0 * i, 0, 0, 0),
                                              random_cloud(200, 10 + static_cast<std::uint64_t>(i), 5.0)));
  store.put_results(s, batch);
  return s;
}

void finish(MapStore& store, SessionId s, bool gps) {
  store.transition(s, SessionState::kProcessing);
  store.settle_placement(s, gps);
  store.transition(s, SessionState::kDone);
}

CrossSessionEdge cross(std::uint64_t kf, SessionId map_session, std::uint64_t map_kf) {
  CrossSessionEdge e;
  e.keyframe_id = kf;
  e.map_session = map_session;
  e.map_keyframe_id = map_kf;
  e.relative = pose_xyz_yaw(0.5, -0.25, 0.0, 0.1);
  e.information = Matrix6d::Identity() * 1e4;
  e.fitness = 0.07;
  return e;
}

}  // namespace

ARTSLAM_STORE_SUITE(Placements);

TEST_P(Placements, TheFirstSessionIsTheFrameALaterOneIsPlacedAmongTheDoneOnes) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const MapId map = store.create_map("town").id;
  const SessionId a = session_with_keyframes(store, map, "a", 4, 0.0);
  EXPECT_TRUE(store.placed_sessions(map, a).empty());
  finish(store, a, false);
  ASSERT_TRUE(store.get_placement(a));
  EXPECT_EQ(store.get_placement(a)->method, PlacementMethod::kFirst) << "no GPS, no priors, nothing else in the map";
  EXPECT_GT(store.get_placement(a)->placed_at, 0.0);

  const SessionId b = session_with_keyframes(store, map, "b", 3, 100.0);
  EXPECT_EQ(store.placed_sessions(map, b), std::vector<SessionId>{a});
  ResultBatch placed;
  placed.priors = std::vector<SessionId>{a};
  placed.cross_edges = {cross(1, a, 2), cross(2, a, 3)};
  PlacementRecord p;
  p.method = PlacementMethod::kLidar;
  p.keyframe_id = 1;
  p.confirmed_keyframe_id = 2;
  p.map_session = a;
  p.map_keyframe_id = 2;
  p.fitness = 0.07;
  p.overlap = 0.96;
  p.scan_context_distance = 0.31;
  p.searches = 4;
  placed.placement = p;
  store.put_results(b, placed);
  finish(store, b, false);

  EXPECT_EQ(store.session_priors(b), std::vector<SessionId>{a});
  const auto got = store.get_placement(b);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->method, PlacementMethod::kLidar) << "settling keeps the relocalisation";
  EXPECT_EQ(*got->keyframe_id, 1u);
  EXPECT_EQ(*got->confirmed_keyframe_id, 2u);
  EXPECT_EQ(*got->map_session, a);
  EXPECT_EQ(*got->map_keyframe_id, 2u);
  EXPECT_DOUBLE_EQ(*got->overlap, 0.96);
  EXPECT_EQ(*got->searches, 4u);
  const auto edges = store.get_cross_edges(b);
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_TRUE(edges[0].relative.isApprox(pose_xyz_yaw(0.5, -0.25, 0.0, 0.1), 1e-12));
  EXPECT_TRUE(edges[0].information.isApprox(Matrix6d::Identity() * 1e4));
  EXPECT_DOUBLE_EQ(*edges[1].fitness, 0.07);
  const auto loops = store.cross_session_loops(map);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0].session, b);
  EXPECT_EQ(loops[0].map_session, a);
  EXPECT_NEAR(loops[0].position.x(), 105.0, 1e-9);
  EXPECT_NEAR(loops[0].map_position.x(), 10.0, 1e-9);
  EXPECT_EQ(store.cross_session_loops(map, a).size(), 0u) << "a found none";

  // A third session is placed among both; one without GPS mapped beside nothing else stays in its own frame.
  const SessionId c = session_with_keyframes(store, map, "c", 2, 50.0);
  EXPECT_EQ(store.placed_sessions(map, c), (std::vector<SessionId>{a, b}));
  ResultBatch own;
  own.priors = std::vector<SessionId>{a, b};
  store.put_results(c, own);
  finish(store, c, false);
  EXPECT_FALSE(store.get_placement(c)) << "had priors, never placed: not in the map frame";
  EXPECT_EQ(store.placed_sessions(map, 0), (std::vector<SessionId>{a, b}));

  // A copy of the store keeps all of it, under the copy's session ids.
  artslam::test::EngineStore copy(GetParam());
  const CopyReport report = copy_store(store, copy.store);
  EXPECT_EQ(report.placements, 2u);
  EXPECT_EQ(report.cross_session_edges, 2u);
  const MapId copied = copy.store.find_map("town")->id;
  const SessionId ca = copy.store.find_session(copied, "a")->id, cb = copy.store.find_session(copied, "b")->id,
                  cc = copy.store.find_session(copied, "c")->id;
  EXPECT_EQ(copy.store.session_priors(cb), std::vector<SessionId>{ca});
  EXPECT_EQ(copy.store.session_priors(cc), (std::vector<SessionId>{ca, cb}));
  EXPECT_EQ(copy.store.get_placement(ca)->method, PlacementMethod::kFirst);
  EXPECT_EQ(*copy.store.get_placement(cb)->map_session, ca);
  const auto copied_edges = copy.store.get_cross_edges(cb);
  ASSERT_EQ(copied_edges.size(), 2u);
  EXPECT_EQ(copied_edges[1].map_session, ca);
  EXPECT_EQ(copied_edges[1].map_keyframe_id, 3u);
  EXPECT_EQ(copy.store.cross_session_loops(copied).size(), 2u);
}

TEST_P(Placements, GpsPlacesASessionUnlessAnotherMadeItsFrameTheMaps) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const MapId with_gps = store.create_map("gps").id;
  const SessionId g = session_with_keyframes(store, with_gps, "g", 2, 0.0);
  finish(store, g, true);
  EXPECT_EQ(store.get_placement(g)->method, PlacementMethod::kGps);

  const MapId mixed = store.create_map("mixed").id;
  const SessionId first = session_with_keyframes(store, mixed, "first", 2, 0.0);
  const SessionId beside = session_with_keyframes(store, mixed, "beside", 2, 0.0);
  finish(store, first, false);
  finish(store, beside, true);  // mapped at the same time, GPS-aligned: not the first session's frame
  EXPECT_EQ(store.get_placement(first)->method, PlacementMethod::kFirst);
  EXPECT_FALSE(store.get_placement(beside));
}

TEST_P(Placements, BadEdgesAreRefusedAndReprocessingForgetsThePlacement) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const MapId map = store.create_map("m").id;
  const SessionId a = session_with_keyframes(store, map, "a", 2, 0.0);
  finish(store, a, false);
  SessionSpec spec = session_named("b");
  spec.keep_raw = true;
  const SessionId b = store.create_session(map, spec).id;
  store.put_results(b, ResultBatch{});
  ResultBatch kfs;
  kfs.keyframes.push_back(keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), random_cloud(100, 3, 5.0)));
  store.put_results(b, kfs);

  ResultBatch bad;
  bad.cross_edges = {cross(0, a, 7)};  // a has no keyframe 7
  EXPECT_EQ(failure_of([&] { store.put_results(b, bad); }).code, StoreErrc::kNotFound);
  bad.cross_edges = {cross(0, b, 0)};
  EXPECT_EQ(failure_of([&] { store.put_results(b, bad); }).code, StoreErrc::kInvalid);
  bad.cross_edges = {};
  bad.priors = std::vector<SessionId>{999};
  EXPECT_EQ(failure_of([&] { store.put_results(b, bad); }).code, StoreErrc::kNotFound);
  bad.priors.reset();
  PlacementRecord half;
  half.method = PlacementMethod::kLidar;  // names no keyframes
  bad.placement = half;
  EXPECT_EQ(failure_of([&] { store.put_results(b, bad); }).code, StoreErrc::kInvalid);
  EXPECT_TRUE(store.get_cross_edges(b).empty()) << "nothing of a refused batch is kept";

  ResultBatch good;
  good.priors = std::vector<SessionId>{a};
  good.cross_edges = {cross(0, a, 1)};
  store.put_results(b, good);
  store.transition(b, SessionState::kProcessing);
  store.transition(b, SessionState::kDone);
  store.reprocess_session(b, "");
  EXPECT_TRUE(store.session_priors(b).empty());
  EXPECT_TRUE(store.get_cross_edges(b).empty());
  EXPECT_FALSE(store.get_placement(b));

  // Deleting an earlier session takes the loops to it along.
  ResultBatch again = kfs;
  again.priors = std::vector<SessionId>{a};
  again.cross_edges = {cross(0, a, 1)};
  store.put_results(b, again);
  store.delete_session(a);
  EXPECT_TRUE(store.get_cross_edges(b).empty());
  EXPECT_TRUE(store.session_priors(b).empty());
}
