// The map-level graph in the store (issue 17; schema v6): optimisations asked for when a session joins its map,
// applied as new trajectory versions with the earlier ones kept, on both engines.
#include <gtest/gtest.h>

#include "storage/copy_store.hpp"
#include "storage/map_optimizer.hpp"
#include "store_helpers.hpp"

using namespace artslam;
using namespace artslam::storage;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;

namespace {

// The truth of both drives: keyframes 5 m apart along x, `lane` m to the left.
Eigen::Isometry3d truth(int i, double lane) { return pose_xyz_yaw(5.0 * i, lane, 0, 0); }

// A session of `map` whose keyframes are stored `offset` m off their truth along y, with odometry edges at the truth.
SessionId drive(MapStore& store, MapId map, const std::string& name, int n, double lane, double offset,
                bool localize = false) {
  SessionSpec spec = session_named(name);
  spec.localize = localize;
  const SessionId s = store.create_session(map, spec).id;
  ResultBatch batch;
  for (int i = 0; i < n; ++i) {
    batch.keyframes.push_back(keyframe_record(static_cast<std::uint64_t>(i), pose_xyz_yaw(0, offset, 0, 0) * truth(i, lane),
                                              random_cloud(100, 20 + static_cast<std::uint64_t>(i), 3.0)));
    if (i > 0)
      batch.edges.push_back(relative_edge(EdgeType::kOdometry, static_cast<std::uint64_t>(i - 1),
                                          static_cast<std::uint64_t>(i), truth(i - 1, lane).inverse() * truth(i, lane),
                                          Matrix6d::Identity() * 1e4));
  }
  store.put_results(s, batch);
  store.transition(s, SessionState::kProcessing);
  return s;
}

// Places `s` by loops from each of its keyframes to those of `a` (at their true relative poses).
void place(MapStore& store, SessionId s, SessionId a, int n, double lane) {
  ResultBatch batch;
  batch.priors = std::vector<SessionId>{a};
  for (int i = 0; i < n; ++i) {
    CrossSessionEdge e;
    e.keyframe_id = static_cast<std::uint64_t>(i);
    e.map_session = a;
    e.map_keyframe_id = static_cast<std::uint64_t>(i);
    e.relative = truth(i, 0.0).inverse() * truth(i, lane);
    e.information = Matrix6d::Identity() * 1e4;
    batch.cross_edges.push_back(e);
  }
  PlacementRecord p;
  p.method = PlacementMethod::kLidar;
  p.keyframe_id = 0;
  p.confirmed_keyframe_id = 1;
  p.map_session = a;
  p.map_keyframe_id = 0;
  batch.placement = p;
  store.put_results(s, batch);
}

}  // namespace

ARTSLAM_STORE_SUITE(MapGraphStore);

TEST_P(MapGraphStore, AJoiningSessionRefinesTheMapAsANewVersionAndTheOldOneStays) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const MapId map = store.create_map("town").id;
  const int n = 8;
  const SessionId a = drive(store, map, "a", n, 0.0, 0.0);
  store.settle_placement(a, false);
  store.transition(a, SessionState::kDone);
  EXPECT_TRUE(store.map_optimizations(map).empty()) << "a session alone asks for nothing";

  // b was placed 0.4 m off (its loops say where it is): its joining asks for an optimisation, runnable once done.
  const SessionId b = drive(store, map, "b", n, 3.5, 0.4);
  place(store, b, a, n, 3.5);
  EXPECT_TRUE(store.runnable_map_optimizations().empty());
  store.settle_placement(b, false);
  store.transition(b, SessionState::kDone);
  const auto runnable = store.runnable_map_optimizations(map);
  ASSERT_EQ(runnable.size(), 1u);
  EXPECT_EQ(runnable[0].session, b);
  EXPECT_EQ(runnable[0].state, MapOptimizationState::kPending);

  const auto a0 = store.keyframe_poses(a), b0 = store.keyframe_poses(b);
  const auto ran = run_pending_map_optimizations(store);
  ASSERT_EQ(ran.size(), 1u);
  const MapOptimizationRecord& r = ran[0];
  EXPECT_EQ(r.state, MapOptimizationState::kDone) << r.error;
  EXPECT_EQ(r.sessions, 2u);
  EXPECT_EQ(r.free_keyframes, 2u * n);
  EXPECT_NEAR(r.max_shift, 0.4, 0.05);
  ASSERT_TRUE(r.finished_at);
  EXPECT_EQ(store.map_optimizations(map).size(), 1u);
  EXPECT_TRUE(store.runnable_map_optimizations().empty());

  // The earliest session holds the frame (no GPS): a does not move, b lands on its lane.
  EXPECT_EQ(store.get_session(a).trajectory_version, 1u);
  EXPECT_EQ(store.get_session(b).trajectory_version, 1u);
  const auto b1 = store.keyframe_poses(b);
  for (int i = 0; i < n; ++i) {
    EXPECT_LT((store.keyframe_poses(a)[static_cast<std::size_t>(i)].pose.translation() - truth(i, 0).translation()).norm(), 1e-6);
    EXPECT_LT((b1[static_cast<std::size_t>(i)].pose.translation() - truth(i, 3.5).translation()).norm(), 1e-3);
  }
  // Version 0 is what each session's own back end left, bit for bit.
  for (std::size_t i = 0; i < b0.size(); ++i) {
    EXPECT_EQ(store.keyframe_poses(b, 0)[i].pose.matrix(), b0[i].pose.matrix());
    EXPECT_EQ(store.keyframe_poses(a, 0)[i].pose.matrix(), a0[i].pose.matrix());
  }
  const auto versions = store.trajectory_versions(b);
  ASSERT_EQ(versions.size(), 1u);
  EXPECT_EQ(versions[0].version, 1u);
  EXPECT_EQ(versions[0].optimization, r.id);
  EXPECT_EQ(failure_of([&] { store.keyframe_poses(b, 2); }).code, StoreErrc::kNotFound);
  // Region queries follow the latest version: b's first keyframe is found where it is now, not where it was.
  const Eigen::Vector3d now = b1[0].pose.translation(), was = b0[0].pose.translation();
  const auto near = [&](const Eigen::Vector3d& p) {
    return store.keyframes_in_box(map, BBox{p - Eigen::Vector3d::Constant(0.05), p + Eigen::Vector3d::Constant(0.05)}, b);
  };
  EXPECT_FALSE(near(now).empty());
  for (const auto& k : near(was)) EXPECT_GT((k.optimized.translation() - was).norm(), 0.1);
  // Applied once: the same result again changes nothing.
  EXPECT_FALSE(store.apply_map_optimization(r.id, 1, MapGraphResult{}));

  // A third session joins; a result solved on the map before the last optimisation is refused.
  const SessionId c = drive(store, map, "c", n, -3.5, -0.3);
  place(store, c, a, n, -3.5);
  store.settle_placement(c, false);
  store.transition(c, SessionState::kDone);
  const auto pending = store.runnable_map_optimizations(map);
  ASSERT_EQ(pending.size(), 1u);
  EXPECT_EQ(failure_of([&] { store.apply_map_optimization(pending[0].id, 0, MapGraphResult{}); }).code, StoreErrc::kConflict);
  EXPECT_EQ(run_map_optimization(store, pending[0]).state, MapOptimizationState::kDone);
  EXPECT_EQ(store.get_session(a).trajectory_version, 2u);
  EXPECT_EQ(store.get_session(c).trajectory_version, 1u);
  // a holds the frame: every version has its keyframes where they were (to the solver's rounding).
  for (std::uint64_t v = 0; v <= 2; ++v)
    EXPECT_LT((store.keyframe_poses(a, v)[3].pose.matrix() - a0[3].pose.matrix()).norm(), 1e-6) << "version " << v;

  // A copy (to the other engine) has the map as it is now, the latest versions, and nothing to run again.
  {
    artslam::test::EngineStore other(GetParam() == artslam::test::Engine::kSqlite ? artslam::test::Engine::kPostgres
                                                                                   : artslam::test::Engine::kSqlite);
    const CopyReport report = copy_store(store, other.store);
    EXPECT_EQ(report.pending_map_optimizations, 0u);
    EXPECT_EQ(report.trajectory_versions, 2u + 2u + 1u);
    const MapId copied = other.store.find_map("town")->id;
    EXPECT_TRUE(other.store.runnable_map_optimizations(copied).empty());
    const auto log = other.store.map_optimizations(copied), source_log = store.map_optimizations(map);
    ASSERT_EQ(log.size(), source_log.size());
    for (std::size_t i = 0; i < log.size(); ++i) {
      EXPECT_EQ(log[i].state, source_log[i].state);
      EXPECT_EQ(log[i].free_keyframes, source_log[i].free_keyframes);
    }
    const auto sessions = other.store.list_sessions(copied);
    ASSERT_EQ(sessions.size(), 3u);
    const std::vector<SessionId> originals{a, b, c};
    for (std::size_t i = 0; i < 3; ++i) {
      const std::uint64_t latest = store.get_session(originals[i]).trajectory_version;
      EXPECT_EQ(sessions[i].trajectory_version, latest);
      EXPECT_EQ(other.store.trajectory_versions(sessions[i].id).size(), store.trajectory_versions(originals[i]).size());
      for (std::uint64_t v = 0; v <= latest; ++v) {  // every version, bit for bit
        const auto want = store.keyframe_poses(originals[i], v), got = other.store.keyframe_poses(sessions[i].id, v);
        ASSERT_EQ(got.size(), want.size());
        for (std::size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].pose.matrix(), want[k].pose.matrix()) << v;
      }
    }
  }

  // A localisation-only session with loops to the map asks for nothing: it does not change the map.
  const SessionId loc = drive(store, map, "loc", n, 3.5, 0.2, true);
  place(store, loc, a, n, 3.5);
  store.settle_placement(loc, false);
  store.transition(loc, SessionState::kDone);
  EXPECT_TRUE(store.runnable_map_optimizations().empty());

  // A reprocess starts b's trajectory over: its versions go.
  store.reprocess_session(b, "");
  EXPECT_EQ(store.get_session(b).trajectory_version, 0u);
  EXPECT_TRUE(store.trajectory_versions(b).empty());
}

TEST_P(MapGraphStore, AJoiningSessionOutsideTheMapFrameOrWithTheGraphOffIsSkipped) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const MapId map = store.create_map("town").id;
  const SessionId a = drive(store, map, "a", 4, 0.0, 0.0);
  store.settle_placement(a, false);
  store.transition(a, SessionState::kDone);
  SessionSpec spec = session_named("off");
  spec.config = "graph:\n  map_graph:\n    enabled: false\n";
  const SessionId off = store.create_session(map, spec).id;
  ResultBatch batch;
  for (int i = 0; i < 4; ++i)
    batch.keyframes.push_back(keyframe_record(static_cast<std::uint64_t>(i), truth(i, 3.5), random_cloud(50, 5, 3.0)));
  store.put_results(off, batch);
  store.transition(off, SessionState::kProcessing);
  place(store, off, a, 4, 3.5);
  store.settle_placement(off, false);
  store.transition(off, SessionState::kDone);
  const auto ran = run_pending_map_optimizations(store, map);
  ASSERT_EQ(ran.size(), 1u);
  EXPECT_EQ(ran[0].state, MapOptimizationState::kSkipped);
  EXPECT_NE(ran[0].error.find("map_graph.enabled"), std::string::npos) << ran[0].error;
  EXPECT_EQ(store.get_session(a).trajectory_version, 0u);
}
