#include <gtest/gtest.h>

#include "storage/copy_store.hpp"
#include "store_helpers.hpp"

using artslam::Scan;
using artslam::storage::EdgeType;
using artslam::storage::KeyframeRecord;
using artslam::storage::MapStore;
using artslam::storage::SessionState;
using artslam::storage::StoreErrc;
using artslam::test::Engine;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::StoreLocation;

namespace {

// A store with a bit of everything: two maps (one with an origin), sessions in every state, raw scans (kept
// and not), GPS, IMU, truth, keyframes with clouds, edges, scan poses, front-end state.
void fill(MapStore& store) {
  const auto town = store.create_map("town", artslam::GeoPoint{45.478, 9.227, 130.0}).id;
  const auto yard = store.create_map("yard").id;
  int seed = 0;
  const auto session = [&](artslam::storage::MapId map, const std::string& name, SessionState state, bool keep) {
    auto spec = session_named(name);
    spec.config = "slam: " + name;
    spec.dataset = R"({"drive":")" + name + R"("})";
    spec.keep_raw = keep;
    spec.expected_scans = 4;
    const auto s = store.create_session(map, spec).id;
    for (std::uint64_t i = 0; i < 4; ++i)
      if (i != 2 || state != SessionState::kReceiving)  // a receiving session still misses seq 2
        store.put_scan(s, Scan{i, 0.1 * static_cast<double>(i), random_cloud(300, ++seed)});
    artslam::GpsFix fix;
    fix.latitude = 45.478, fix.longitude = 9.227, fix.altitude = 130, fix.stamp = 0.05;
    store.put_gps(s, std::vector{fix});
    artslam::ImuSample imu;
    imu.stamp = 0.02;
    imu.linear_acceleration = Eigen::Vector3d(0.1, 0.2, 9.8);
    store.put_imu(s, std::vector{imu});
    artslam::Trajectory truth;
    for (int i = 0; i < 4; ++i) truth.poses.push_back(pose_xyz_yaw(i, 0, 0, 0.1 * i));
    store.put_ground_truth(s, truth);
    artslam::storage::ResultBatch batch;
    for (std::uint64_t k = 0; k < 3; ++k)
      batch.keyframes.push_back(keyframe_record(k, pose_xyz_yaw(5.0 * static_cast<double>(k), 1, 0, 0.2), random_cloud(500, ++seed, 10)));
    batch.edges.push_back(artslam::storage::relative_edge(EdgeType::kOdometry, 0, 1, pose_xyz_yaw(5, 0, 0, 0),
                                                           artslam::Matrix6d::Identity() * 3));
    batch.edges.push_back(artslam::storage::relative_edge(EdgeType::kLoop, 0, 2, pose_xyz_yaw(10, 0, 0, 0),
                                                           artslam::Matrix6d::Identity() * 7));
    batch.frames.resize(3);
    for (std::uint64_t i = 0; i < 3; ++i) {
      batch.frames[i].seq = i;
      batch.frames[i].pose = pose_xyz_yaw(static_cast<double>(i), 0, 0, 0);
      batch.frames[i].keyframe = i == 0;
    }
    batch.frontend = artslam::storage::FrontEndState{2, {1, 2, 3, 4}};
    store.put_results(s, batch);
    if (state != SessionState::kReceiving) store.transition(s, state == SessionState::kFailed ? SessionState::kFailed : SessionState::kProcessing, "lost its GPS");
    if (state == SessionState::kDone) store.transition(s, SessionState::kDone);
  };
  session(town, "receiving", SessionState::kReceiving, false);
  session(town, "processing", SessionState::kProcessing, false);
  session(town, "done", SessionState::kDone, false);
  session(yard, "kept", SessionState::kDone, true);
  session(yard, "failed", SessionState::kFailed, false);
}

// Everything a user sees of a store, compared between two of them.
void expect_same(const MapStore& a, const MapStore& b) {
  const auto maps_a = a.list_maps(), maps_b = b.list_maps();
  ASSERT_EQ(maps_a.size(), maps_b.size());
  for (std::size_t m = 0; m < maps_a.size(); ++m) {
    const auto &ma = maps_a[m], &mb = maps_b[m];
    EXPECT_EQ(ma.name, mb.name);
    EXPECT_EQ(ma.origin.has_value(), mb.origin.has_value());
    if (ma.origin) {
      EXPECT_EQ(ma.origin->latitude, mb.origin->latitude);
    }
    const auto sa = a.list_sessions(ma.id), sb = b.list_sessions(mb.id);
    ASSERT_EQ(sa.size(), sb.size()) << ma.name;
    for (std::size_t i = 0; i < sa.size(); ++i) {
      const auto &x = sa[i], &y = sb[i];
      SCOPED_TRACE(x.name);
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.state, y.state);
      EXPECT_EQ(x.error, y.error);
      EXPECT_EQ(x.config, y.config);
      EXPECT_EQ(x.dataset, y.dataset);
      EXPECT_EQ(x.keep_raw, y.keep_raw);
      EXPECT_EQ(x.expected_scans, y.expected_scans);
      EXPECT_EQ(x.scans_received, y.scans_received);
      EXPECT_EQ(x.scans_in_inbox, y.scans_in_inbox);
      EXPECT_EQ(x.frames, y.frames);
      EXPECT_EQ(x.keyframes, y.keyframes);
      EXPECT_EQ(x.edges, y.edges);
      EXPECT_EQ(x.loops, y.loops);
      EXPECT_EQ(x.gps_fixes, y.gps_fixes);
      EXPECT_EQ(x.imu_samples, y.imu_samples);
      EXPECT_EQ(x.ground_truth, y.ground_truth);
      EXPECT_EQ(x.created_at, y.created_at);
      EXPECT_EQ(a.missing_scans(x.id).count, b.missing_scans(y.id).count);
      for (std::uint64_t seq = 0; seq < 4; ++seq) {
        const auto p = a.get_scan(x.id, seq), q = b.get_scan(y.id, seq);
        ASSERT_EQ(p.has_value(), q.has_value()) << "scan " << seq;
        if (p) {
          EXPECT_EQ(p->cloud->points, q->cloud->points) << "raw scans are copied bit for bit";
        }
      }
      const auto ka = a.load_keyframes(x.id), kb = b.load_keyframes(y.id);
      ASSERT_EQ(ka.size(), kb.size());
      for (std::size_t k = 0; k < ka.size(); ++k) {
        EXPECT_TRUE(ka[k].optimized.isApprox(kb[k].optimized, 1e-12));
        EXPECT_TRUE(ka[k].keyframe->odom.isApprox(kb[k].keyframe->odom, 1e-12));
        ASSERT_EQ(ka[k].keyframe->cloud->size(), kb[k].keyframe->cloud->size());
        for (std::size_t p = 0; p < ka[k].keyframe->cloud->size(); ++p)
          ASSERT_LE((ka[k].keyframe->cloud->points[p] - kb[k].keyframe->cloud->points[p]).norm(), 1e-5);
      }
      const auto ea = a.get_edges(x.id), eb = b.get_edges(y.id);
      ASSERT_EQ(ea.size(), eb.size());
      for (std::size_t e = 0; e < ea.size(); ++e) {
        EXPECT_EQ(ea[e].kind, eb[e].kind);
        EXPECT_EQ(ea[e].information, eb[e].information);
      }
      const auto fa = a.get_frame_poses(x.id), fb = b.get_frame_poses(y.id);
      ASSERT_EQ(fa.size(), fb.size());
      for (std::size_t f = 0; f < fa.size(); ++f) EXPECT_TRUE(fa[f].pose.isApprox(fb[f].pose, 1e-12));
      EXPECT_EQ(a.get_ground_truth(x.id).poses.size(), b.get_ground_truth(y.id).poses.size());
      const auto sa_state = a.load_frontend_state(x.id), sb_state = b.load_frontend_state(y.id);
      ASSERT_EQ(sa_state.has_value(), sb_state.has_value());
      if (sa_state) {
        EXPECT_EQ(sa_state->bytes, sb_state->bytes);
      }
    }
  }
}

}  // namespace

TEST(CopyStore, SqliteToPostgresAndBackKeepsEveryMapSessionKeyframeEdgeAndTruth) {
  StoreLocation sqlite(Engine::kSqlite), postgres(Engine::kPostgres), back(Engine::kSqlite, "back.db");
  const auto source = sqlite.open();
  fill(*source);
  const auto pg = postgres.open();
  const auto report = artslam::storage::copy_store(*source, *pg);
  EXPECT_EQ(report.maps, 2u);
  EXPECT_EQ(report.sessions, 5u);
  EXPECT_EQ(report.keyframes, 15u);
  EXPECT_EQ(report.edges, 10u);
  expect_same(*source, *pg);
  EXPECT_EQ(pg->integrity_check(), "ok");

  const auto returned = back.open();
  artslam::storage::copy_store(*pg, *returned);
  expect_same(*source, *returned);
  EXPECT_EQ(returned->integrity_check(), "ok");

  const auto again = failure_of([&] { artslam::storage::copy_store(*source, *pg); });
  EXPECT_EQ(again.code, StoreErrc::kConflict) << "a destination with the same map names is refused";
  EXPECT_NE(again.message.find("'town'"), std::string::npos) << again.message;
  EXPECT_EQ(pg->list_maps().size(), 2u) << "nothing copied";
}
