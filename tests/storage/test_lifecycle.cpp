#include <gtest/gtest.h>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::Scan;
using artslam::storage::BBox;
using artslam::storage::Database;
using artslam::storage::EdgeType;
using artslam::storage::KeyframeRecord;
using artslam::storage::MapStore;
using artslam::storage::SqliteMapStore;
using artslam::storage::OpenMode;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

constexpr const char* kTables[] = {"maps",      "sessions",      "scans", "gps_fixes",   "imu_samples",   "keyframes",
                                   "keyframe_data", "keyframe_bounds", "edges", "frame_poses", "frontend_state"};

std::map<std::string, std::int64_t> row_counts(const artslam::test::StoreLocation& location) {
  std::map<std::string, std::int64_t> out;
  for (const char* t : kTables) out[t] = location.query_int(std::string("SELECT count(*) FROM ") + t);  // our names
  return out;
}

// A session with a bit of everything.
void fill(MapStore& store, artslam::storage::SessionId s, std::uint64_t seed) {
  for (std::uint64_t i = 0; i < 3; ++i) store.put_scan(s, Scan{i, 0.1 * static_cast<double>(i), random_cloud(100, seed + i)});
  artslam::GpsFix fix;
  fix.latitude = 45, fix.longitude = 9;
  store.put_gps(s, std::vector{fix});
  store.put_imu(s, std::vector{artslam::ImuSample{}});
  std::vector<KeyframeRecord> kfs;
  for (std::uint64_t i = 0; i < 3; ++i)
    kfs.push_back(keyframe_record(i, pose_xyz_yaw(5.0 * static_cast<double>(i), 0, 0, 0), random_cloud(200, seed + 10 + i, 10)));
  artslam::storage::ResultBatch batch;
  batch.keyframes = kfs;
  batch.edges.push_back(artslam::storage::relative_edge(EdgeType::kOdometry, 0, 1, pose_xyz_yaw(5, 0, 0, 0),
                                                         artslam::Matrix6d::Identity()));
  batch.edges.push_back(artslam::storage::relative_edge(EdgeType::kLoop, 0, 2, pose_xyz_yaw(10, 0, 0, 0),
                                                         artslam::Matrix6d::Identity()));
  batch.frames.resize(3);
  for (std::uint64_t i = 0; i < 3; ++i) batch.frames[i].seq = i;
  batch.frontend = artslam::storage::FrontEndState{2, {1, 2, 3}};
  store.put_results(s, batch);
}

}  // namespace

ARTSLAM_STORE_SUITE(Lifecycle);

TEST_P(Lifecycle, DeletingASessionTakesAllItsRowsAndNoOthers) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto m = store.create_map("m");
  const auto gone = store.create_session(m.id, session_named("gone"));
  const auto kept = store.create_session(m.id, session_named("kept"));
  fill(store, gone.id, 0);
  fill(store, kept.id, 100);
  const auto before = row_counts(es.location);
  EXPECT_EQ(before.at("keyframe_bounds"), 6);
  store.delete_session(gone.id);
  const auto after = row_counts(es.location);
  for (const char* t : kTables) {
    const std::int64_t per_session = std::string(t) == "maps" ? 0 : before.at(t) / 2;
    EXPECT_EQ(after.at(t), before.at(t) - per_session) << t;
  }
  EXPECT_EQ(store.keyframes_in_box(m.id, BBox::xy(-100, -100, 100, 100)).size(), 3u);
  EXPECT_EQ(failure_of([&] { store.get_session(gone.id); }).code, StoreErrc::kNotFound);
  EXPECT_EQ(failure_of([&] { store.delete_session(gone.id); }).code, StoreErrc::kNotFound);
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST_P(Lifecycle, DeletingAMapCascadesToEverything) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto m = store.create_map("m");
  const auto other = store.create_map("other");
  fill(store, store.create_session(m.id, session_named("a")).id, 0);
  fill(store, store.create_session(m.id, session_named("b")).id, 50);
  fill(store, store.create_session(other.id, session_named("c")).id, 100);
  store.delete_map(m.id);
  const auto after = row_counts(es.location);
  EXPECT_EQ(after.at("maps"), 1);
  EXPECT_EQ(after.at("sessions"), 1);
  EXPECT_EQ(after.at("keyframes"), 3);
  EXPECT_EQ(after.at("keyframe_data"), 3);
  EXPECT_EQ(after.at("keyframe_bounds"), 3) << "the R*Tree rows go with their keyframes";
  EXPECT_EQ(after.at("edges"), 2);
  EXPECT_EQ(after.at("scans"), 3);
  EXPECT_EQ(after.at("frontend_state"), 1);
  EXPECT_FALSE(store.find_map("m"));
  EXPECT_EQ(store.integrity_check(), "ok");
}

TEST(Lifecycle, BackupOpensAndMatchesWhileTheStoreIsInUse) {
  TempDir dir;
  SqliteMapStore store(dir / "live.db");
  const auto m = store.create_map("m", artslam::GeoPoint{45, 9, 100});
  const auto s = store.create_session(m.id, session_named("s"));
  fill(store, s.id, 0);
  store.backup(dir / "copy.db");
  // The live store goes on; the copy is the state at the backup.
  store.put_scan(s.id, Scan{3, 0.3, random_cloud(100, 9)});
  EXPECT_EQ(failure_of([&] { store.backup(dir / "copy.db"); }).code, StoreErrc::kConflict) << "never overwritten";

  SqliteMapStore copy(dir / "copy.db");
  EXPECT_EQ(copy.integrity_check(), "ok");
  const auto cm = copy.find_map("m");
  ASSERT_TRUE(cm);
  EXPECT_DOUBLE_EQ(cm->origin->latitude, 45);
  const auto cs = copy.find_session(cm->id, "s");
  ASSERT_TRUE(cs);
  EXPECT_EQ(cs->scans_received, 3u);
  const auto live = store.get_session(s.id);
  EXPECT_EQ(cs->keyframes, live.keyframes);
  EXPECT_EQ(cs->edges, live.edges);
  for (std::uint64_t i = 0; i < 3; ++i) {
    const auto a = store.get_keyframe(s.id, i), b = copy.get_keyframe(cs->id, i);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->keyframe->cloud->points, b->keyframe->cloud->points);
    EXPECT_EQ(a->optimized.matrix(), b->optimized.matrix());
  }
  EXPECT_EQ(copy.keyframes_in_box(cm->id, BBox::xy(-100, -100, 100, 100)).size(), 3u);
  EXPECT_EQ(copy.load_frontend_state(cs->id)->bytes, (std::vector<std::uint8_t>{1, 2, 3}));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
}

TEST(Lifecycle, ReclaimingSpaceShrinksTheFileAfterDeletes) {
  TempDir dir;
  const auto path = dir / "v.db";
  artslam::storage::SessionId s = 0;
  {
    SqliteMapStore store(path);
    s = store.create_session(store.create_map("m").id, session_named("big")).id;
    for (std::uint64_t i = 0; i < 40; ++i) store.put_scan(s, Scan{i, 0.0, random_cloud(5000, i)});
  }
  const auto full = std::filesystem::file_size(path);
  {
    SqliteMapStore store(path);
    store.delete_session(s);
    store.reclaim_space();
  }
  const auto after = std::filesystem::file_size(path);
  EXPECT_LT(after * 4, full) << full << " -> " << after;
  EXPECT_EQ(SqliteMapStore(path).integrity_check(), "ok");
}
