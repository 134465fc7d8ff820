#include <gtest/gtest.h>

#include "core/config/config.hpp"
#include "core/io/dataset.hpp"
#include "core/temp_dir.hpp"
#include "storage/map_store.hpp"
#include "storage/session_processor.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using namespace artslam::storage;
using artslam::test::TempDir;

namespace {

// A session holding the whole simulated drive: scans, GPS, IMU, the calibration, a sequential config.
SessionId fill_session(MapStore& store, const Dataset& dataset, const std::string& name) {
  SlamConfig config;
  config.run.threaded = false;
  const MapInfo map = store.find_map("m") ? *store.find_map("m") : store.create_map("m");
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
  MapStore store(dir / "store.db");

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
  MapStore store(dir / "store.db");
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
