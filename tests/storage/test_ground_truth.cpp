#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/temp_dir.hpp"
#include "storage/blob_codec.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/sqlite_map_store.hpp"
#include "storage/schema.hpp"
#include "storage/store_open.hpp"
#include "store_helpers.hpp"

// A session's ground truth in the store (schema v2): replaced as a whole in any state, kept through a
// reprocess, deleted with its session or map; and a v1 file (made by the v1 SQL) migrates keeping its data.

using artslam::Trajectory;
using artslam::storage::Database;
using artslam::storage::MapStore;
using artslam::storage::SqliteMapStore;
using artslam::storage::OpenMode;
using artslam::storage::SessionState;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::pose_xyz_yaw;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

Trajectory truth_of(int n, double step) {
  Trajectory t;
  for (int i = 0; i < n; ++i) t.poses.push_back(pose_xyz_yaw(step * i, 0.5 * i, 0, 0.01 * i));
  return t;
}

std::int64_t truth_rows(const artslam::test::StoreLocation& location) {
  return location.query_int("SELECT count(*) FROM ground_truth");
}

}  // namespace

ARTSLAM_STORE_SUITE(GroundTruth);

TEST_P(GroundTruth, IsReplacedAsAWholeInAnyStateAndCounted) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto map = store.create_map("m");
  const auto s = store.create_session(map.id, session_named("s"));
  EXPECT_EQ(store.get_session(s.id).ground_truth, 0u);
  EXPECT_TRUE(store.get_ground_truth(s.id).poses.empty());

  store.put_ground_truth(s.id, truth_of(5, 2.0));
  const Trajectory back = store.get_ground_truth(s.id);
  ASSERT_EQ(back.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(back.poses[i].isApprox(truth_of(5, 2.0).poses[i], 1e-15)) << i;
  EXPECT_EQ(store.get_session(s.id).ground_truth, 5u);

  store.transition(s.id, SessionState::kProcessing);
  store.transition(s.id, SessionState::kDone);
  store.put_ground_truth(s.id, truth_of(3, 1.0));  // a done session takes a new truth
  EXPECT_EQ(store.get_session(s.id).ground_truth, 3u);
  EXPECT_DOUBLE_EQ(store.get_ground_truth(s.id).poses[2].translation().x(), 2.0);
}

TEST_P(GroundTruth, ANonFinitePoseIsRefusedNamingItsSeqAndTheOldTruthStands) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto s = store.create_session(store.create_map("m").id, session_named("s"));
  store.put_ground_truth(s.id, truth_of(4, 1.0));
  Trajectory bad = truth_of(6, 3.0);
  bad.poses[5].translation().y() = std::numeric_limits<double>::quiet_NaN();
  const auto f = failure_of([&] { store.put_ground_truth(s.id, bad); });
  EXPECT_TRUE(f.thrown);
  EXPECT_EQ(f.code, StoreErrc::kInvalid);
  EXPECT_NE(f.message.find("scan 5"), std::string::npos) << f.message;
  EXPECT_EQ(store.get_ground_truth(s.id).size(), 4u);
  EXPECT_EQ(failure_of([&] { store.put_ground_truth(999, truth_of(2, 1.0)); }).code, StoreErrc::kNotFound);
}

TEST_P(GroundTruth, GoesWithItsSessionAndItsMapButStaysThroughAReprocess) {
  artslam::storage::StoreOptions options;
  options.keep_raw = true;  // a reprocess needs the raw scans
  artslam::test::EngineStore es(GetParam(), options);
  MapStore& store = es.store;
  const auto map = store.create_map("m");
  const auto a = store.create_session(map.id, session_named("a"));
  const auto b = store.create_session(map.id, session_named("b"));
  const auto other = store.create_session(store.create_map("other").id, session_named("c"));
  for (const auto id : {a.id, b.id, other.id}) store.put_ground_truth(id, truth_of(3, 1.0));

  store.transition(a.id, SessionState::kProcessing);
  store.transition(a.id, SessionState::kDone);
  store.reprocess_session(a.id, "");
  EXPECT_EQ(store.get_session(a.id).ground_truth, 3u);

  store.delete_session(b.id);
  EXPECT_EQ(truth_rows(es.location), 6);
  store.delete_map(map.id);
  EXPECT_EQ(truth_rows(es.location), 3);
  EXPECT_EQ(store.get_session(other.id).ground_truth, 3u);
}

// A store as the v1 build wrote it: the v1 SQL only, filled by plain SQL, then opened by this build.
TEST(GroundTruth, AVersion1StoreMigratesToTheCurrentVersionKeepingAllItsData) {
  using namespace artslam::storage;
  TempDir dir;
  const auto path = dir / "v1.db";
  const Eigen::Isometry3d kf_pose = pose_xyz_yaw(10, 20, 1, 0.3), frame_pose = pose_xyz_yaw(11, 20, 1, 0.3);
  const auto cloud = artslam::test::random_cloud(500, 3, 5.0);
  {
    auto db = open_store(path, true, 1000, schema_migrations().first(1));
    ASSERT_EQ(db->query_int("PRAGMA user_version"), 1);
    db->exec_script(
        "INSERT INTO maps (id, name, origin_latitude, origin_longitude, origin_altitude, created_at) "
        "VALUES (1, 'town', 45.5, 9.2, 130, 1000);"
        "INSERT INTO sessions (id, map_id, name, state, config, dataset, expected_scans, scans_received, created_at, "
        "updated_at) VALUES (7, 1, 'drive', 'processing', 'run: {}', '{}', 2, 2, 1000, 1001);"
        "INSERT INTO gps_fixes VALUES (7, 0.5, 45.5, 9.2, 130, zeroblob(72), 4, 9);");
    auto kf = db->prepare(
        "INSERT INTO keyframes (kf, session_id, keyframe_id, scan_seq, stamp, accum_distance, odom, optimized, points, "
        "min_x, min_y, min_z, max_x, max_y, max_z) VALUES (1, 7, 0, 0, 0.0, 0.0, ?1, ?1, ?2, -5, -5, -1, 5, 5, 1)");
    kf.bind_blob(1, pose_blob(kf_pose)).bind(2, static_cast<std::int64_t>(cloud->size()));
    kf.run();
    auto data = db->prepare("INSERT INTO keyframe_data (kf, cloud) VALUES (1, ?)");
    data.bind_blob(1, encode_cloud(*cloud, {}));
    data.run();
    db->exec_script("INSERT INTO keyframe_bounds VALUES (1, 1, 1, 5, 15, 15, 25, 0, 2);");
    auto frames = db->prepare(
        "INSERT INTO frame_poses (session_id, seq, stamp, pose, keyframe_id, flags) VALUES (7, ?1, ?2, ?3, 0, ?4)");
    frames.bind(1, 0).bind(2, 0.0).bind_blob(3, pose_blob(kf_pose)).bind(4, 1);
    frames.run();
    frames.reset();
    frames.bind(1, 1).bind(2, 0.1).bind_blob(3, pose_blob(frame_pose)).bind(4, 2);
    frames.run();
  }
  SqliteMapStore store(path);
  {
    Database db(path.string(), OpenMode::kReadOnly);
    EXPECT_EQ(db.query_int("PRAGMA user_version"), current_schema_version());
  }
  const auto map = store.find_map("town");
  ASSERT_TRUE(map);
  ASSERT_TRUE(map->origin);
  EXPECT_DOUBLE_EQ(map->origin->latitude, 45.5);
  const auto s = store.get_session(7);
  EXPECT_EQ(s.name, "drive");
  EXPECT_EQ(s.state, SessionState::kProcessing);
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(s.keyframes, 1u);
  EXPECT_EQ(s.gps_fixes, 1u);
  EXPECT_EQ(s.ground_truth, 0u);
  const auto kf = store.get_keyframe(7, 0);
  ASSERT_TRUE(kf);
  EXPECT_EQ(kf->keyframe->cloud->size(), cloud->size());
  EXPECT_TRUE(kf->optimized.isApprox(kf_pose, 1e-15));
  EXPECT_TRUE(store.optimized_frame_poses(7)[1].pose.isApprox(frame_pose, 1e-12));
  EXPECT_EQ(store.map_extent(map->id).keyframes, 1u);
  // And the new table works on the migrated file.
  store.put_ground_truth(7, truth_of(2, 1.0));
  EXPECT_EQ(store.get_session(7).ground_truth, 2u);
  EXPECT_EQ(store.integrity_check(), "ok");
}
