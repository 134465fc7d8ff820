// Issue 17: a map-level optimisation killed (SIGKILL) while it solves or writes, then run again after the restart,
// ends where an uninterrupted one ends (within 1 mm), each optimisation applied once, the store intact.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "child_process.hpp"
#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "storage/store_helpers.hpp"

using namespace artslam;
using namespace artslam::storage;
using artslam::test::ChildProcess;
using artslam::test::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr int kKeyframes = 1500;  // per session: an optimisation of ~4500 nodes takes long enough to be cut
constexpr double kRadius = 400.0;

// A ring road driven three times, in lanes `lane` m apart; keyframe i on the ring at angle 2πi/n.
Eigen::Isometry3d on_ring(int i, double lane) {
  const double a = 2 * M_PI * i / kKeyframes, r = kRadius + lane;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
  return T;
}

// A session whose stored poses drifted (a yaw error growing along the ring) from truth that its odometry edges
// measure; with `map_session`, loops to its keyframes at every other keyframe, and a lidar placement.
SessionId ring_session(MapStore& store, MapId map, const std::string& name, double lane, double drift,
                       std::optional<SessionId> map_session) {
  SessionSpec spec = artslam::test::session_named(name);
  spec.config = "graph:\n  map_graph:\n    window_radius: 5000.0\n    max_free_keyframes: 100000\n";
  const SessionId s = store.create_session(map, spec).id;
  store.transition(s, SessionState::kProcessing);
  ResultBatch batch;
  const auto cloud = artslam::test::random_cloud(8, 3, 2.0);
  for (int i = 0; i < kKeyframes; ++i) {
    const Eigen::Isometry3d stored =
        Eigen::Isometry3d(Eigen::AngleAxisd(drift * i / kKeyframes, Eigen::Vector3d::UnitZ())) * on_ring(i, lane);
    batch.keyframes.push_back(artslam::test::keyframe_record(static_cast<std::uint64_t>(i), stored, cloud));
    if (i > 0)
      batch.edges.push_back(relative_edge(EdgeType::kOdometry, static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(i),
                                          on_ring(i - 1, lane).inverse() * on_ring(i, lane), Matrix6d::Identity() * 1e4));
    if (map_session && i % 2 == 0) {
      CrossSessionEdge e;
      e.keyframe_id = static_cast<std::uint64_t>(i);
      e.map_session = *map_session;
      e.map_keyframe_id = static_cast<std::uint64_t>(i);
      e.relative = on_ring(i, 0.0).inverse() * on_ring(i, lane);
      e.information = Matrix6d::Identity() * 1e3;
      batch.cross_edges.push_back(e);
    }
  }
  if (map_session) {
    batch.priors = std::vector<SessionId>{*map_session};
    PlacementRecord p;
    p.method = PlacementMethod::kLidar;
    p.keyframe_id = 0;
    p.confirmed_keyframe_id = 2;
    p.map_session = *map_session;
    p.map_keyframe_id = 0;
    batch.placement = p;
  }
  store.put_results(s, batch);
  store.settle_placement(s, false);
  store.transition(s, SessionState::kDone);  // b and c: asks for an optimisation
  return s;
}

struct Poses {
  std::vector<std::vector<KeyframePose>> latest, first;
  std::vector<std::uint64_t> versions;
  std::vector<MapOptimizationRecord> optimizations;
};

Poses read(const fs::path& file) {
  SqliteMapStore store(file);
  Poses p;
  const MapId map = store.find_map("ring")->id;
  for (const auto& s : store.list_sessions(map)) {
    p.latest.push_back(store.keyframe_poses(s.id));
    p.first.push_back(store.keyframe_poses(s.id, 0));
    p.versions.push_back(s.trajectory_version);
  }
  p.optimizations = store.map_optimizations(map);
  EXPECT_EQ(store.integrity_check(), "ok");
  return p;
}

double worst_difference(const std::vector<std::vector<KeyframePose>>& a, const std::vector<std::vector<KeyframePose>>& b) {
  double worst = 0;
  EXPECT_EQ(a.size(), b.size());
  for (std::size_t s = 0; s < a.size() && s < b.size(); ++s) {
    EXPECT_EQ(a[s].size(), b[s].size());
    for (std::size_t k = 0; k < a[s].size() && k < b[s].size(); ++k)
      worst = std::max(worst, (a[s][k].pose.translation() - b[s][k].pose.translation()).norm());
  }
  return worst;
}

int optimize_map(const fs::path& store, const fs::path& dir, const std::string& tag) {
  ChildProcess child(ARTSLAM_CLI, {"optimize-map", store.string()}, dir / (tag + ".out"), dir / (tag + ".err"));
  const auto code = child.wait(std::chrono::minutes(5));
  EXPECT_TRUE(code) << tag;
  EXPECT_EQ(code.value_or(-1), 0) << child.err();
  return code.value_or(-1);
}

}  // namespace

TEST(MapGraphCrash, AnOptimisationKilledHalfWayIsRunAgainToTheSameResult) {
  TempDir dir;
  const fs::path base = dir.path() / "base.db";
  {
    SqliteMapStore store(base);
    const MapId map = store.create_map("ring").id;
    const SessionId a = ring_session(store, map, "a", 0.0, 0.0, std::nullopt);
    ring_session(store, map, "b", 3.5, 0.004, a);
    ring_session(store, map, "c", -3.5, -0.004, a);
    ASSERT_EQ(store.runnable_map_optimizations(map).size(), 2u);
  }
  const Poses before = read(base);

  // Uninterrupted: the reference, and how long a run takes (process start and store opening included).
  const fs::path reference = dir.path() / "reference.db";
  fs::copy_file(base, reference);
  const auto begin = std::chrono::steady_clock::now();
  optimize_map(reference, dir.path(), "reference");
  const double run_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
  const Poses expected = read(reference);
  ASSERT_EQ(expected.optimizations.size(), 2u);
  for (const auto& o : expected.optimizations) ASSERT_EQ(o.state, MapOptimizationState::kDone) << o.error;
  EXPECT_GT(worst_difference(expected.latest, before.latest), 0.5) << "the optimisation must move the map";
  std::printf("uninterrupted: %.0f ms for both optimisations (%.0f + %.0f ms solving)\n", run_ms,
              expected.optimizations[0].ms, expected.optimizations[1].ms);

  // Killed at moments spread over a run, then run again (the restart): the same map, nothing applied twice.
  constexpr int kRounds = 8;
  int cut = 0;
  for (int round = 0; round < kRounds; ++round) {
    bool was_cut = false;
    const fs::path file = dir.path() / ("crash" + std::to_string(round) + ".db");
    fs::copy_file(base, file);
    {
      ChildProcess child(ARTSLAM_CLI, {"optimize-map", file.string()}, dir.path() / "crash.out", dir.path() / "crash.err");
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(run_ms * (round + 0.5) / kRounds));
      child.signal(SIGKILL);
      const auto code = child.wait(std::chrono::seconds(30));
      ASSERT_TRUE(code);
      was_cut = *code == -SIGKILL;
      cut += was_cut;
    }
    optimize_map(file, dir.path(), "restart");
    const Poses got = read(file);
    const double worst = worst_difference(got.latest, expected.latest);
    EXPECT_LT(worst, 1e-3) << "round " << round;
    EXPECT_EQ(worst_difference(got.first, before.latest), 0.0) << "version 0 is what the sessions' back ends left";
    EXPECT_EQ(got.versions, expected.versions) << "round " << round;
    ASSERT_EQ(got.optimizations.size(), 2u);
    for (const auto& o : got.optimizations) EXPECT_EQ(o.state, MapOptimizationState::kDone) << o.error;
    std::printf("round %d: killed after %.0f ms (%s), after the restart %.2g m from the uninterrupted result\n", round,
                run_ms * (round + 0.5) / kRounds, was_cut ? "cut" : "it had ended", worst);
  }
  EXPECT_GE(cut, kRounds / 2) << "too few kills landed while it ran";
}
