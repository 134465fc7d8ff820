#include <gtest/gtest.h>

#include "core/config/config.hpp"
#include "core/io/dataset.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "storage/session_processor.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using namespace artslam::storage;
using artslam::test::TempDir;

namespace {

// A session holding the whole simulated drive: scans, GPS, IMU, the calibration, a sequential config. Each in a
// map of its own unless told: a session of a map is placed among the map's earlier sessions (issue 17), so two
// runs of one drive compared with each other must not share a map.
SessionId fill_session(MapStore& store, const Dataset& dataset, const std::string& name,
                       const std::string& map_name = "") {
  SlamConfig config;
  config.run.threaded = false;
  const std::string m = map_name.empty() ? "map-" + name : map_name;
  const MapInfo map = store.find_map(m) ? *store.find_map(m) : store.create_map(m);
  SessionSpec spec;
  spec.name = name;
  spec.config = to_yaml(config);
  std::string T = "[";
  for (int i = 0; i < 16; ++i) T += (i ? "," : "") + std::to_string(dataset.T_lidar_imu->matrix()(i / 4, i % 4));
  spec.dataset = "{\"T_lidar_imu\": " + T + "]}";
  spec.expected_scans = dataset.size();
  const SessionInfo session = store.create_session(map.id, spec);
  store.put_gps(session.id, dataset.gps);
  store.put_imu(session.id, dataset.imu);
  for (std::size_t i = 0; i < dataset.size(); ++i) store.put_scan(session.id, dataset.load_scan(i));
  store.transition(session.id, SessionState::kProcessing);
  return session.id;
}

}  // namespace

// A session processed in one go, and the same session processed by a processor that is dropped after an
// acknowledged step (as a crash would leave the store) and rebuilt from the store: the same trajectory.
TEST(SessionProcessorSim, AResumedSessionEndsWithTheSameTrajectory) {
  TempDir dir;
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 80;
  sc.seed = 5;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset dataset = open_dataset(dir / "drive");
  SqliteMapStore store(dir / "store.db");

  const SessionId whole = fill_session(store, dataset, "whole");
  {
    SessionProcessor p(store, whole);
    EXPECT_EQ(p.step(), dataset.size());
    EXPECT_TRUE(p.ready_to_finish());
    p.finish(dir / "products");
  }
  EXPECT_EQ(store.get_session(whole).state, SessionState::kDone);
  EXPECT_TRUE(std::filesystem::exists(dir / "products" / "map.pcd"));
  EXPECT_TRUE(std::filesystem::exists(dir / "products" / "map_utm.pcd"));
  EXPECT_TRUE(store.get_map(store.get_session(whole).map_id).origin);  // anchored by its GPS

  const SessionId resumed = fill_session(store, dataset, "resumed");
  std::size_t done = 0;
  for (const std::size_t chunk : {23u, 17u}) {
    SessionProcessor p(store, resumed);  // a new processor each time: everything comes from the store
    done += p.step(chunk);
    EXPECT_EQ(p.progress().scans_processed, done);
  }
  {
    SessionProcessor p(store, resumed);
    done += p.step();
    EXPECT_EQ(done, dataset.size());
    p.finish();
  }
  const auto a = store.optimized_frame_poses(whole);
  const auto b = store.optimized_frame_poses(resumed);
  ASSERT_EQ(a.size(), dataset.size());
  ASSERT_EQ(b.size(), dataset.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, (a[i].pose.translation() - b[i].pose.translation()).norm());
  EXPECT_LT(worst, 1e-3) << "metres";
  EXPECT_EQ(store.list_keyframes(whole).size(), store.list_keyframes(resumed).size());
}

TEST(SessionProcessorSim, AGapIsWaitedFor) {
  TempDir dir;
  sim::SimConfig sc;
  sc.frames = 12;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset dataset = open_dataset(dir / "drive");
  SqliteMapStore store(dir / "store.db");
  const MapInfo map = store.create_map("m");
  SessionSpec spec;
  spec.name = "s";
  const SessionInfo s = store.create_session(map.id, spec);
  for (std::size_t i : {0u, 1u, 2u, 4u, 5u}) store.put_scan(s.id, dataset.load_scan(i));
  SessionProcessor p(store, s.id);
  EXPECT_EQ(p.step(), 3u);  // 3 is missing
  EXPECT_EQ(p.step(), 0u);
  store.put_scan(s.id, dataset.load_scan(3));
  EXPECT_EQ(p.step(), 3u);
  EXPECT_FALSE(p.ready_to_finish());  // still receiving
}

namespace {

// The loops of a stored session as (older keyframe, newer keyframe) pairs.
std::vector<std::pair<std::uint64_t, std::uint64_t>> stored_loops(const MapStore& store, SessionId session) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  for (const auto& e : store.loop_edges(store.get_session(session).map_id, session)) out.emplace_back(e.from, e.to);
  return out;
}

}  // namespace

// One pipeline: the drive read from its files (artslam run) and the same drive through the store (artslam run
// --store, the server's processor) give the same per-scan trajectory and the same loops, whether the GPS is in
// the store before the scans or arrives in pieces after them while the session is still receiving. Every kind
// of edge is stored with its measurement and information.
TEST(SessionProcessorSim, OfflineAndStoreGiveTheSameTrajectoryAndLoopsWhateverTheGpsOrder) {
  TempDir dir;
  sim::SimConfig sc;
  sc.scenario = sim::Scenario::kLoop;
  sc.frames = 250;  // closes 5 loops
  sc.seed = 2;
  sim::simulate_drive(sc, dir / "drive");
  const Dataset dataset = open_dataset(dir / "drive");
  SlamConfig config;
  config.run.threaded = false;
  const OfflineRun offline = run_offline(dataset, config);
  ASSERT_GE(offline.loops.size(), 1u) << "the drive should close a loop";
  ASSERT_TRUE(offline.enu);

  SqliteMapStore store(dir / "store.db");
  const SessionId first = fill_session(store, dataset, "gps-first");
  {
    SessionProcessor p(store, first);
    while (p.step(25) > 0) {
    }
    p.finish();
  }
  // GPS and IMU after the scans, in pieces, while receiving (nothing declared: the pipeline waits for them).
  const MapInfo map = store.create_map("late");
  SessionSpec spec;
  spec.name = "gps-late";
  spec.config = to_yaml(config);
  spec.dataset = store.get_session(first).dataset;
  spec.expected_scans = dataset.size();
  const SessionId late = store.create_session(map.id, spec).id;
  {
    SessionProcessor p(store, late);
    for (std::size_t i = 0; i < dataset.size(); ++i) store.put_scan(late, dataset.load_scan(i));
    p.step(100);
    const std::size_t parts = 4;
    for (std::size_t k = 0; k < parts; ++k) {
      const auto part = [&](const auto& all) {
        using T = typename std::decay_t<decltype(all)>::value_type;
        return std::vector<T>(all.begin() + static_cast<std::ptrdiff_t>(all.size() * k / parts),
                              all.begin() + static_cast<std::ptrdiff_t>(all.size() * (k + 1) / parts));
      };
      store.put_gps(late, part(dataset.gps));
      store.put_imu(late, part(dataset.imu));
      p.step(60);
    }
    store.transition(late, SessionState::kProcessing);
    while (p.step(50) > 0) {
    }
    p.finish();
  }

  for (const SessionId s : {first, late}) {
    const auto frames = store.optimized_frame_poses(s);
    ASSERT_EQ(frames.size(), offline.frames.size());
    double worst = 0;
    for (std::size_t i = 0; i < frames.size(); ++i)
      worst = std::max(worst, (frames[i].pose.translation() - offline.frames[i].pose.translation()).norm());
    EXPECT_LT(worst, 1e-3) << "metres, session " << s;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> expected;
    for (const auto& l : offline.loops) expected.emplace_back(l.from, l.to);
    EXPECT_EQ(stored_loops(store, s), expected) << "session " << s;
  }
  // Edges of every kind, each with a square, finite information.
  std::map<EdgeType, std::size_t> kinds;
  for (const auto& e : store.get_edges(first)) {
    ++kinds[e.kind];
    EXPECT_EQ(e.information.rows(), e.information.cols());
    EXPECT_TRUE(e.information.allFinite());
  }
  EXPECT_EQ(kinds[EdgeType::kOdometry], offline.keyframes.size() - 1);
  EXPECT_EQ(kinds[EdgeType::kLoop], offline.loops.size());
  EXPECT_EQ(kinds[EdgeType::kGps], offline.gps_usage.priors);
  EXPECT_EQ(kinds[EdgeType::kImu], offline.gps_usage.imu_priors);
}
