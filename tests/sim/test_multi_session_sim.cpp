// Many drives, one map (issue 17), end to end on simulated drives of one town: the first with GPS builds the
// map, the second and third, without GPS, other routes, other starts, and with parked cars moved, are placed
// in it and close loops across sessions.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/config/config.hpp"
#include "core/eval/ate.hpp"
#include "core/eval/map_consistency.hpp"
#include "core/io/dataset.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/pipeline/offline_run.hpp"
#include "core/temp_dir.hpp"
#include "core/util/geometry.hpp"
#include "storage/session_processor.hpp"
#include "core/eval/umeyama.hpp"
#include "storage/map_optimizer.hpp"
#include "storage/sqlite_map_store.hpp"
#include "tools/sim/simulate.hpp"

using namespace artslam;
using artslam::test::TempDir;

namespace {

struct Drive {
  sim::SimConfig sim;
  std::filesystem::path dir;
  Trajectory truth;  // ENU, the town's frame
  OfflineRun run;
};

sim::SimConfig town_drive(int variant, bool gps, std::uint64_t scene) {
  sim::SimConfig c;
  c.town_seed = 5;
  c.town_block_m = 40.0;
  c.route_variant = variant;
  c.scene_seed = scene;
  c.gps = gps;
  c.seed = 40 + static_cast<std::uint64_t>(variant);
  c.frames = 120;
  c.length_m = 120.0;
  return c;
}

PointCloud map_cloud(const OfflineRun& run, const Similarity3& T = {}) {
  PointCloud out;
  for (std::size_t i = 0; i < run.keyframes.size(); ++i) {
    Eigen::Isometry3d pose = run.keyframe_poses[i];
    pose.linear() = T.rotation * pose.linear();
    pose.translation() = T * run.keyframe_poses[i].translation();
    const Eigen::Isometry3f Tf = pose.cast<float>();
    for (const auto& p : run.keyframes[i]->cloud->points) out.points.push_back(Tf * p);
  }
  return out;
}

class MultiSessionSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    config_ = new SlamConfig(load_config_layers({std::string(ARTSLAM_SOURCE_DIR) + "/configs/default.yaml",
                                                 std::string(ARTSLAM_SOURCE_DIR) + "/configs/sim.yaml"}));
    drives_ = new std::vector<Drive>;
    const sim::SimConfig configs[] = {town_drive(0, true, 0), town_drive(6, false, 11), town_drive(4, false, 12)};
    PriorMap map;
    OfflineMap joined;
    for (std::size_t s = 0; s < 3; ++s) {
      Drive d;
      d.sim = configs[s];
      d.dir = dir_->path() / ("drive" + std::to_string(s));
      sim::simulate_drive(d.sim, d.dir);
      d.truth = read_kitti_trajectory(d.dir / "groundtruth/poses_lidar_enu_kitti.txt");
      const Dataset dataset = open_dataset(d.dir);
      d.run = run_offline(dataset, *config_, {}, joined);
      add_to_map(map, d.run, static_cast<std::int64_t>(s + 1));
      if (!joined.origin && d.run.enu) joined.origin = d.run.enu->origin();
      joined.prior = std::make_shared<const PriorMap>(map);
      drives_->push_back(std::move(d));
    }
  }
  // A session of `map` holding a whole drive (scans, GPS, IMU, the calibration), uploaded and ready to map.
  static storage::SessionId upload(storage::MapStore& store, storage::MapId map, const std::string& name,
                                   const Dataset& dataset, bool localize) {
    storage::SessionSpec spec;
    spec.name = name;
    spec.config = to_yaml(*config_);
    std::string T = "[";
    for (int i = 0; i < 16; ++i) T += (i ? "," : "") + std::to_string(dataset.T_lidar_imu->matrix()(i / 4, i % 4));
    spec.dataset = "{\"T_lidar_imu\": " + T + "]}";
    spec.expected_scans = dataset.size();
    spec.localize = localize;
    const storage::SessionId id = store.create_session(map, spec).id;
    store.put_gps(id, dataset.gps);
    store.put_imu(id, dataset.imu);
    for (std::size_t i = 0; i < dataset.size(); ++i) store.put_scan(id, dataset.load_scan(i));
    store.transition(id, storage::SessionState::kProcessing);
    return id;
  }
  static void TearDownTestSuite() {
    delete drives_;
    delete config_;
    delete dir_;
  }
  static TempDir* dir_;
  static SlamConfig* config_;
  static std::vector<Drive>* drives_;
};
TempDir* MultiSessionSim::dir_ = nullptr;
SlamConfig* MultiSessionSim::config_ = nullptr;
std::vector<Drive>* MultiSessionSim::drives_ = nullptr;

}  // namespace

// One test, one simulation of the drives (each test of a suite runs in a process of its own under ctest).
TEST_F(MultiSessionSim, ThreeDrivesOfOneTownArePlacedInOneMapOfflineAndThroughTheStore) {
  const auto& d = *drives_;
  ASSERT_EQ(d.size(), 3u);
  ASSERT_TRUE(d[0].run.enu);  // the first drive's GPS anchored the map
  // The map frame against the truth's, once, from the first session: then every session in that one frame.
  const Similarity3 T = compute_ate(d[0].truth, d[0].run.map_trajectory(), Alignment::se3).transform;
  const PointCloud first = map_cloud(d[0].run, T);
  for (std::size_t s = 0; s < d.size(); ++s) {
    const OfflineRun& run = d[s].run;
    EXPECT_TRUE(run.placed) << "session " << s;
    const AteResult ate = compute_ate(d[s].truth, transform_trajectory(run.map_trajectory(), T), Alignment::none);
    std::size_t cross = 0;
    for (const auto& loop : run.loops) cross += is_map_node(loop.from);
    std::printf("session %zu: placed %d (searches %zu, map keyframe %zu, fitness %.3f), ATE in the map frame rmse "
                "%.3f max %.3f m, %zu cross-session loops\n",
                s, run.placed, run.placement ? run.placement->searches : 0,
                run.placement ? run.placement->proposed.map_keyframe : 0, run.placement ? run.placement->proposed.fitness : 0.0,
                ate.stats.rmse, ate.stats.max, cross);
    EXPECT_LT(ate.stats.rmse, 0.3) << "session " << s;
    if (s == 0) continue;
    EXPECT_TRUE(run.placement);
    EXPECT_GE(cross, 2u);
    const ConsistencyResult c = point_to_plane_consistency(map_cloud(run, T), first, 0.5, 10, 3);
    std::printf("session %zu against session 0: %zu samples, point-to-plane median %.4f m, mean %.4f m\n", s,
                c.samples, c.distance.median, c.distance.mean);
    EXPECT_GT(c.samples, 1000u);
    EXPECT_LT(c.distance.median, 0.05) << "session " << s;
  }

  // The same three drives uploaded into one map of a store (the server's processor). The first two one after the
  // other: each placed as the offline run placed it, the same cross-session loops, the same trajectory; what is
  // stored says how each session is in the map frame. The store keeps keyframe clouds to its 1 mm quantum (and in
  // Morton order), so the map a later session is placed in is the offline run's within that: fitness agrees to
  // 1 %, the trajectory to millimetres (the first session, placed in nothing, to 1 mm as any resumed session). The
  // third starts while the second is being mapped: it is placed among the first alone, and the map-level
  // optimisation links it to the second where they overlap (sessions mapped at the same time).
  {
    using namespace artslam::storage;
    SqliteMapStore store(dir_->path() / "town.db");
    const MapInfo map = store.create_map("town");
    std::vector<SessionId> ids;
    SessionId third = 0;
    for (std::size_t s = 0; s < d.size(); ++s) {
      const SessionId id =
          s == 2 ? third : upload(store, map.id, "drive" + std::to_string(s), open_dataset(d[s].dir), false);
      if (s == 1) {
        third = upload(store, map.id, "drive2", open_dataset(d[2].dir), false);
        SessionProcessor p(store, third);
        p.step(60);  // its first results record its priors: the first session alone
      }
      if (s != 2) {
        SessionProcessor p(store, id);
        p.step(60);  // then a new processor: a resume must join the same map
      }
      SessionProcessor p(store, id);
      while (p.step(60) > 0) {
      }
      p.finish();
      ids.push_back(id);

      EXPECT_EQ(store.session_priors(id),
                s == 2 ? std::vector<SessionId>{ids[0]} : std::vector<SessionId>(ids.begin(), ids.end() - 1));
      const auto placement = store.get_placement(id);
      ASSERT_TRUE(placement) << "session " << s;
      EXPECT_EQ(placement->method, s == 0 ? PlacementMethod::kGps : PlacementMethod::kLidar);
      if (s == 2) continue;  // placed in another map than the offline run's (the first session's alone)
      const OfflineRun& run = d[s].run;
      if (s > 0) {
        ASSERT_TRUE(run.placement);
        EXPECT_EQ(*placement->keyframe_id, run.placement->proposed.query);
        EXPECT_EQ(*placement->confirmed_keyframe_id, run.placement->confirmed.query);
        EXPECT_NEAR(*placement->fitness, run.placement->proposed.fitness, 1e-2 * run.placement->proposed.fitness);
      }
      std::size_t cross = 0;
      for (const auto& loop : run.loops) cross += is_map_node(loop.from);
      EXPECT_EQ(store.get_cross_edges(id).size(), cross) << "session " << s;
      const auto frames = store.optimized_frame_poses(id);
      ASSERT_EQ(frames.size(), run.frames.size());
      double worst = 0;
      for (std::size_t i = 0; i < frames.size(); ++i)
        worst = std::max(worst, (frames[i].pose.translation() - run.frames[i].pose.translation()).norm());
      EXPECT_LT(worst, s == 0 ? 1e-3 : 5e-3) << "metres, session " << s;
    }
    const auto third_edges = store.get_cross_edges(ids[2]);
    EXPECT_FALSE(third_edges.empty());
    EXPECT_TRUE(std::none_of(third_edges.begin(), third_edges.end(),
                             [&](const CrossSessionEdge& e) { return e.map_session == ids[1]; }))
        << "mapped at the same time, the third session's back end never saw the second";
    // The map lists its cross-session loops with both ends.
    const auto loops = store.cross_session_loops(map.id);
    ASSERT_FALSE(loops.empty());
    for (const auto& l : loops) {
      EXPECT_LT(l.map_session, l.session);
      EXPECT_LT((l.position - l.map_position).norm(), 45.0);
    }

    // The map-level graph: the second and third sessions joined the map (each asked for an optimisation when it was
    // done); run as the server's workers run them. Earlier sessions are refined and versioned, version 0 kept bit
    // for bit; every session stays within the bars in the map frame, against the common truth.
    std::vector<std::vector<KeyframePose>> first_version;
    for (const SessionId id : ids) first_version.push_back(store.keyframe_poses(id));
    const auto runnable = store.runnable_map_optimizations(map.id);
    ASSERT_EQ(runnable.size(), 2u);
    EXPECT_EQ(runnable[0].session, ids[1]);
    EXPECT_EQ(runnable[1].session, ids[2]);
    const auto ran = run_pending_map_optimizations(store, map.id);
    ASSERT_EQ(ran.size(), 2u);
    // The second session's joining links it to the third (done, mapped at the same time); the third's finds them.
    EXPECT_GE(ran[0].links, 2u);
    EXPECT_EQ(ran[1].links, 0u);
    std::size_t linked = 0;
    for (const auto& e : store.get_cross_edges(ids[1])) linked += e.map_session == ids[2];
    EXPECT_EQ(linked, ran[0].links);
    for (const auto& r : ran) {
      EXPECT_EQ(r.state, MapOptimizationState::kDone) << r.error;
      EXPECT_GE(r.sessions, 2u);
      std::printf("map optimisation %lld (session %lld joined): %zu sessions, %zu links to sessions mapped at the same "
                  "time, %zu keyframes free, %zu held, %zu edges, %d iterations, %.1f ms, largest move %.4f m\n",
                  static_cast<long long>(r.id), static_cast<long long>(r.session), r.sessions, r.links, r.free_keyframes,
                  r.fixed_keyframes, r.edges, r.iterations, r.ms, r.max_shift);
    }
    EXPECT_TRUE(store.runnable_map_optimizations(map.id).empty());
    const auto trajectory = [&](SessionId id, std::optional<std::uint64_t> version) {
      Trajectory t;
      for (const auto& f : store.optimized_frame_poses(id, version)) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
      return transform_trajectory(t, T);
    };
    const auto cloud = [&](SessionId id, std::optional<std::uint64_t> version = std::nullopt) {
      PointCloud out;
      const auto poses = store.keyframe_poses(id, version);
      std::size_t i = 0;
      for (const auto& k : store.load_keyframes(id)) {
        const Eigen::Isometry3d& at = poses[i++].pose;
        Eigen::Isometry3d pose = at;
        pose.linear() = T.rotation * pose.linear();
        pose.translation() = T * at.translation();
        const Eigen::Isometry3f Tf = pose.cast<float>();
        for (const auto& p : k.keyframe->cloud->points) out.points.push_back(Tf * p);
      }
      return out;
    };
    // The map against the truth as a whole: one rigid alignment of every session's trajectory at once (the map
    // frame's own offset from the truth's, what GPS leaves uncertain, taken out), per version.
    const auto joint_frame = [&](std::optional<std::uint64_t> version) {
      std::vector<Eigen::Vector3d> est, gt;
      for (std::size_t s = 0; s < ids.size(); ++s) {
        const auto frames = store.optimized_frame_poses(ids[s], version);
        for (std::size_t i = 0; i < frames.size() && i < d[s].truth.poses.size(); ++i)
          est.push_back(frames[i].pose.translation()), gt.push_back(d[s].truth.poses[i].translation());
      }
      Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(est.size())), dst(3, static_cast<Eigen::Index>(gt.size()));
      for (std::size_t i = 0; i < est.size(); ++i)
        src.col(static_cast<Eigen::Index>(i)) = est[i], dst.col(static_cast<Eigen::Index>(i)) = gt[i];
      return umeyama(src, dst, false);
    };
    const Similarity3 joint_before = joint_frame(0), joint_after = joint_frame(std::nullopt);
    const auto in_frame = [&](SessionId id, std::optional<std::uint64_t> version, const Similarity3& frame) {
      Trajectory t;
      for (const auto& f : store.optimized_frame_poses(id, version)) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
      return transform_trajectory(t, frame);
    };
    const PointCloud first_cloud = cloud(ids[0]);
    for (std::size_t s = 0; s < ids.size(); ++s) {
      const SessionInfo info = store.get_session(ids[s]);
      EXPECT_GE(info.trajectory_version, 1u) << "session " << s;
      EXPECT_EQ(store.trajectory_versions(ids[s]).size(), info.trajectory_version);
      const auto old = store.keyframe_poses(ids[s], 0);
      ASSERT_EQ(old.size(), first_version[s].size());
      for (std::size_t k = 0; k < old.size(); ++k) EXPECT_EQ(old[k].pose.matrix(), first_version[s][k].pose.matrix());
      const AteResult before = compute_ate(d[s].truth, trajectory(ids[s], 0), Alignment::none);
      const AteResult after = compute_ate(d[s].truth, trajectory(ids[s], std::nullopt), Alignment::none);
      const AteResult joint0 = compute_ate(d[s].truth, in_frame(ids[s], 0, joint_before), Alignment::none);
      const AteResult joint1 = compute_ate(d[s].truth, in_frame(ids[s], std::nullopt, joint_after), Alignment::none);
      const AteResult shape0 = compute_ate(d[s].truth, trajectory(ids[s], 0), Alignment::se3);
      const AteResult shape1 = compute_ate(d[s].truth, trajectory(ids[s], std::nullopt), Alignment::se3);
      std::printf("session %zu: trajectory version %llu; ATE rmse before -> after the map graph: in the first session's "
                  "frame %.4f -> %.4f m, the map aligned as a whole %.4f -> %.4f m, alone %.4f -> %.4f m\n",
                  s, static_cast<unsigned long long>(info.trajectory_version), before.stats.rmse, after.stats.rmse,
                  joint0.stats.rmse, joint1.stats.rmse, shape0.stats.rmse, shape1.stats.rmse);
      EXPECT_LT(after.stats.rmse, 0.3) << "session " << s;
      // The map may move as a whole within what GPS leaves open (a centimetre here); its shape must not suffer.
      EXPECT_LT(joint1.stats.rmse, joint0.stats.rmse + 0.002) << "session " << s;
      EXPECT_LT(shape1.stats.rmse, shape0.stats.rmse + 0.001) << "session " << s;
      if (s == 0) continue;
      const ConsistencyResult c = point_to_plane_consistency(cloud(ids[s]), first_cloud, 0.5, 10, 3);
      std::printf("session %zu against session 0 after the map graph: point-to-plane median %.4f m\n", s, c.distance.median);
      EXPECT_LT(c.distance.median, 0.05) << "session " << s;
    }
    EXPECT_THROW(store.keyframe_poses(ids[0], store.get_session(ids[0]).trajectory_version + 1), StoreError);
    // The two sessions mapped at the same time, on each other's surfaces before and after their links.
    const ConsistencyResult pair0 = point_to_plane_consistency(cloud(ids[2], 0), cloud(ids[1], 0), 0.5, 10, 3);
    const ConsistencyResult pair1 = point_to_plane_consistency(cloud(ids[2]), cloud(ids[1]), 0.5, 10, 3);
    std::printf("session 2 against session 1 (mapped at the same time): point-to-plane median %.4f m before the map "
                "graph, %.4f m after\n", pair0.distance.median, pair1.distance.median);
    EXPECT_LT(pair1.distance.median, 0.05);
    EXPECT_LE(pair1.distance.median, pair0.distance.median + 0.001);

    // A localisation-only drive (the third drive's route again, another day): located in the map, the map unchanged.
    std::vector<std::vector<KeyframeRecord>> before;
    for (const SessionId id : ids) before.push_back(store.load_keyframes(id));
    const MapExtent extent = store.map_extent(map.id);
    sim::SimConfig again = d[2].sim;
    again.seed += 1000;  // other noise
    again.scene_seed = 77;  // other cars moved
    const auto dir = dir_->path() / "localize";
    sim::simulate_drive(again, dir);
    const SessionId loc = upload(store, map.id, "localize", open_dataset(dir), true);
    {
      SessionProcessor p(store, loc);
      while (p.step(60) > 0) {
      }
      p.finish();
    }
    EXPECT_TRUE(store.get_session(loc).localize);
    EXPECT_EQ(store.session_priors(loc), ids);
    ASSERT_TRUE(store.get_placement(loc));
    EXPECT_EQ(store.get_placement(loc)->method, PlacementMethod::kLidar);
    Trajectory located;
    for (const auto& f : store.optimized_frame_poses(loc)) located.stamps.push_back(f.stamp), located.poses.push_back(f.pose);
    const Similarity3 T = compute_ate(d[0].truth, d[0].run.map_trajectory(), Alignment::se3).transform;
    const Trajectory truth = read_kitti_trajectory(dir / "groundtruth/poses_lidar_enu_kitti.txt");
    const AteResult ate = compute_ate(truth, transform_trajectory(located, T), Alignment::none);
    std::printf("localisation-only session: placed at keyframe %llu, ATE in the map frame rmse %.3f max %.3f m\n",
                static_cast<unsigned long long>(*store.get_placement(loc)->keyframe_id), ate.stats.rmse, ate.stats.max);
    EXPECT_LT(ate.stats.rmse, 0.2);
    // The map is as it was: the same keyframes bit for bit, the same extent, and the session is no one's prior.
    for (std::size_t s = 0; s < ids.size(); ++s) {
      const auto after = store.load_keyframes(ids[s]);
      ASSERT_EQ(after.size(), before[s].size());
      for (std::size_t k = 0; k < after.size(); ++k) {
        EXPECT_EQ(after[k].optimized.matrix(), before[s][k].optimized.matrix());
        EXPECT_EQ(after[k].keyframe->cloud->points, before[s][k].keyframe->cloud->points);
      }
    }
    const MapExtent now = store.map_extent(map.id);
    EXPECT_EQ(now.keyframes, extent.keyframes);
    EXPECT_EQ(now.bounds->min, extent.bounds->min);
    EXPECT_EQ(now.bounds->max, extent.bounds->max);
    EXPECT_EQ(store.placed_sessions(map.id, 0), ids);
    EXPECT_TRUE(store.keyframes_in_box(map.id, *extent.bounds, loc).empty());
  }
  // Two drives without GPS uploaded at once into a new map: neither has anything to be placed in while it runs. The
  // first done becomes the map's frame; the other asks for a map-level optimisation, which places it after the fact
  // (its poses moved into the map frame as version 1) and joins it to the first.
  {
    using namespace artslam::storage;
    SqliteMapStore store(dir_->path() / "pair.db");
    const MapInfo map = store.create_map("pair");
    const SessionId a = upload(store, map.id, "a", open_dataset(d[1].dir), false);
    const SessionId b = upload(store, map.id, "b", open_dataset(d[2].dir), false);
    {
      SessionProcessor p(store, b);
      p.step(60);  // b starts while a is being mapped: no prior
    }
    for (const SessionId id : {a, b}) {
      SessionProcessor p(store, id);
      while (p.step(60) > 0) {
      }
      p.finish();
    }
    ASSERT_TRUE(store.get_placement(a));
    EXPECT_EQ(store.get_placement(a)->method, PlacementMethod::kFirst);
    EXPECT_FALSE(store.get_placement(b)) << "nothing placed it while it ran";
    const auto ran = run_pending_map_optimizations(store, map.id);
    ASSERT_EQ(ran.size(), 1u);
    EXPECT_EQ(ran[0].session, b);
    EXPECT_EQ(ran[0].state, MapOptimizationState::kDone) << ran[0].error;
    const auto placed = store.get_placement(b);
    ASSERT_TRUE(placed);
    EXPECT_EQ(placed->method, PlacementMethod::kLidar);
    EXPECT_EQ(placed->map_session, a);
    EXPECT_GT(ran[0].links, 0u) << "placed, it is linked to the first where they overlap";
    EXPECT_EQ(store.get_cross_edges(b).size(), 2u + ran[0].links);
    // b against the truth in a's frame (brought onto the truth once, from a's trajectory).
    const auto trajectory_of = [&](SessionId id, std::optional<std::uint64_t> version) {
      Trajectory t;
      for (const auto& f : store.optimized_frame_poses(id, version)) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
      return t;
    };
    const Similarity3 Ta = compute_ate(d[1].truth, trajectory_of(a, std::nullopt), Alignment::se3).transform;
    const AteResult own = compute_ate(d[2].truth, transform_trajectory(trajectory_of(b, 0), Ta), Alignment::none);
    const AteResult after = compute_ate(d[2].truth, transform_trajectory(trajectory_of(b, std::nullopt), Ta), Alignment::none);
    std::printf("placed after the fact at keyframe %llu (%llu searches): ATE in the first's frame rmse %.3f m in its "
                "own frame, %.4f m placed; %zu loops to the first\n",
                static_cast<unsigned long long>(*placed->keyframe_id), static_cast<unsigned long long>(placed->searches.value_or(0)),
                own.stats.rmse, after.stats.rmse, store.get_cross_edges(b).size());
    EXPECT_LT(after.stats.rmse, 0.3);
    EXPECT_GE(store.get_session(b).trajectory_version, 1u);
  }
}
