#include <gtest/gtest.h>

#include "core/config/config.hpp"
#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::Scan;
using artslam::storage::MapStore;
using artslam::storage::SessionSpec;
using artslam::storage::SessionState;
using artslam::storage::StoreErrc;
using artslam::storage::StoreOptions;
using artslam::test::failure_of;
using artslam::test::random_cloud;
using artslam::test::session_named;

namespace {

using Fixture = artslam::test::EngineStore;

}  // namespace

ARTSLAM_STORE_SUITE(Maps);
ARTSLAM_STORE_SUITE(Sessions);

TEST_P(Maps, CreateFindListAndNamesAreUnique) {
  Fixture f(GetParam());
  const auto a = f.store.create_map("alpha");
  const auto b = f.store.create_map("beta", artslam::GeoPoint{45.0, 9.0, 120.0});
  EXPECT_FALSE(a.origin);
  ASSERT_TRUE(b.origin);
  EXPECT_DOUBLE_EQ(b.origin->longitude, 9.0);
  EXPECT_EQ(f.store.find_map("alpha")->id, a.id);
  EXPECT_FALSE(f.store.find_map("gamma"));
  EXPECT_EQ(f.store.list_maps().size(), 2u);
  EXPECT_EQ(failure_of([&] { f.store.create_map("alpha"); }).code, StoreErrc::kConflict);
  EXPECT_EQ(failure_of([&] { f.store.create_map(""); }).code, StoreErrc::kInvalid);
  EXPECT_EQ(failure_of([&] { f.store.get_map(999); }).code, StoreErrc::kNotFound);
  // A name with SQL in it is only a name.
  const auto odd = f.store.create_map("x'); DROP TABLE maps; --");
  EXPECT_EQ(f.store.get_map(odd.id).name, "x'); DROP TABLE maps; --");
  EXPECT_EQ(f.store.list_maps().size(), 3u);
}

TEST_P(Maps, OriginIsSetOnceFromTheFirstGoodFix) {
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  const artslam::GeoPoint origin{45.478, 9.227, 130.0};
  EXPECT_TRUE(f.store.set_map_origin(m.id, origin));
  EXPECT_FALSE(f.store.set_map_origin(m.id, origin));  // the same again: nothing to do
  const auto moved = failure_of([&] { f.store.set_map_origin(m.id, artslam::GeoPoint{45.5, 9.2, 130.0}); });
  EXPECT_EQ(moved.code, StoreErrc::kConflict);
  EXPECT_NE(moved.message.find("'m'"), std::string::npos);
  EXPECT_DOUBLE_EQ(f.store.get_map(m.id).origin->latitude, 45.478);
  EXPECT_EQ(failure_of([&] { f.store.set_map_origin(m.id, artslam::GeoPoint{95.0, 0, 0}); }).code, StoreErrc::kInvalid);
}

TEST_P(Sessions, CreateWithConfigSnapshotAndMetadata) {
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  artslam::SlamConfig config;
  config.tracker.keyframe_delta_trans = 3.5;
  SessionSpec spec = session_named("drive_0013");
  spec.config = artslam::to_yaml(config);
  spec.dataset = R"({"kind": "kitti_raw", "frames": 64})";
  spec.expected_scans = 64;
  const auto s = f.store.create_session(m.id, spec);
  EXPECT_EQ(s.state, SessionState::kReceiving);
  EXPECT_EQ(s.map_id, m.id);
  EXPECT_EQ(s.expected_scans, 64u);
  EXPECT_FALSE(s.keep_raw);
  const auto back = f.store.get_session(s.id);
  EXPECT_EQ(back.dataset, spec.dataset);
  // The snapshot reproduces the config exactly.
  artslam::SlamConfig loaded;
  artslam::apply_yaml(loaded, back.config, "session config");
  EXPECT_DOUBLE_EQ(loaded.tracker.keyframe_delta_trans, 3.5);
  EXPECT_EQ(artslam::to_yaml(loaded), spec.config);
  // Names are unique per map, not per store.
  EXPECT_EQ(failure_of([&] { f.store.create_session(m.id, spec); }).code, StoreErrc::kConflict);
  const auto other = f.store.create_map("other");
  EXPECT_NO_THROW(f.store.create_session(other.id, spec));
  EXPECT_EQ(f.store.list_sessions(m.id).size(), 1u);
  EXPECT_EQ(failure_of([&] { f.store.create_session(12345, spec); }).code, StoreErrc::kNotFound);
}

TEST_P(Sessions, StateMachineAllowsOnlyItsSteps) {
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  const auto s = f.store.create_session(m.id, session_named("s"));
  // receiving -> done skips processing.
  const auto skip = failure_of([&] { f.store.transition(s.id, SessionState::kDone); });
  EXPECT_EQ(skip.code, StoreErrc::kConflict);
  EXPECT_NE(skip.message.find("cannot go from receiving to done"), std::string::npos) << skip.message;
  EXPECT_NE(skip.message.find("'s'"), std::string::npos);
  EXPECT_TRUE(f.store.transition(s.id, SessionState::kProcessing));
  EXPECT_FALSE(f.store.transition(s.id, SessionState::kProcessing));  // already there
  EXPECT_EQ(failure_of([&] { f.store.transition(s.id, SessionState::kReceiving); }).code, StoreErrc::kConflict);
  EXPECT_TRUE(f.store.transition(s.id, SessionState::kFailed, "registration diverged at scan 12"));
  EXPECT_EQ(f.store.get_session(s.id).error, "registration diverged at scan 12");
  EXPECT_TRUE(f.store.transition(s.id, SessionState::kProcessing));  // retry
  EXPECT_EQ(f.store.get_session(s.id).error, "");
  EXPECT_TRUE(f.store.transition(s.id, SessionState::kDone));
  EXPECT_EQ(f.store.list_sessions(SessionState::kDone).size(), 1u);
  EXPECT_EQ(failure_of([&] { f.store.transition(999, SessionState::kDone); }).code, StoreErrc::kNotFound);
}

TEST_P(Sessions, TheSchemaItselfRefusesAnIllegalStep) {
  // Another writer going behind the API meets the trigger.
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  const auto s = f.store.create_session(m.id, session_named("s"));
  auto db = f.location.raw_connection();
  auto q = db->cached("UPDATE sessions SET state = 'done' WHERE id = ?");
  q->bind(1, s.id);
  try {
    q->run();
    FAIL() << "the trigger let receiving -> done through";
  } catch (const artslam::storage::StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("illegal session state transition"), std::string::npos);
  }
}

TEST_P(Sessions, RawScansAreDroppedWhenDoneUnlessKept) {
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  const auto drop = f.store.create_session(m.id, session_named("drop"));
  SessionSpec keep_spec = session_named("keep");
  keep_spec.keep_raw = true;
  const auto keep = f.store.create_session(m.id, keep_spec);
  for (auto id : {drop.id, keep.id}) {
    for (std::uint64_t i = 0; i < 3; ++i) f.store.put_scan(id, Scan{i, 0.1 * static_cast<double>(i), random_cloud(100, i)});
    f.store.transition(id, SessionState::kProcessing);
    EXPECT_EQ(f.store.get_session(id).scans_in_inbox, 3u) << "kept while processing";
    f.store.transition(id, SessionState::kDone);
  }
  EXPECT_EQ(f.store.get_session(drop.id).scans_in_inbox, 0u);
  EXPECT_EQ(f.store.get_session(drop.id).scans_received, 3u);
  EXPECT_FALSE(f.store.get_scan(drop.id, 0));
  EXPECT_EQ(f.store.get_session(keep.id).scans_in_inbox, 3u);
  EXPECT_TRUE(f.store.get_scan(keep.id, 2));
}

TEST_P(Sessions, StoreWideKeepRawDefault) {
  StoreOptions options;
  options.keep_raw = true;
  Fixture f(GetParam(), options);
  MapStore& store = f.store;
  const auto m = store.create_map("m");
  EXPECT_TRUE(store.create_session(m.id, session_named("s")).keep_raw);
  SessionSpec spec = session_named("t");
  spec.keep_raw = false;
  EXPECT_FALSE(store.create_session(m.id, spec).keep_raw);
}

TEST_P(Sessions, ReprocessClearsResultsAndNeedsTheRawScans) {
  Fixture f(GetParam());
  const auto m = f.store.create_map("m");
  SessionSpec spec = session_named("kept");
  spec.keep_raw = true;
  spec.config = "old";
  const auto s = f.store.create_session(m.id, spec);
  f.store.put_scan(s.id, Scan{0, 0.0, random_cloud(100, 1)});
  f.store.transition(s.id, SessionState::kProcessing);
  f.store.put_keyframes(s.id, std::vector{artslam::test::keyframe_record(0, Eigen::Isometry3d::Identity(), random_cloud(50, 2))});
  artslam::FramePose frame;
  f.store.put_frame_poses(s.id, std::vector{frame});
  EXPECT_EQ(failure_of([&] { f.store.reprocess_session(s.id, "new"); }).code, StoreErrc::kConflict) << "still processing";
  f.store.transition(s.id, SessionState::kDone);
  f.store.reprocess_session(s.id, "new");
  const auto after = f.store.get_session(s.id);
  EXPECT_EQ(after.state, SessionState::kProcessing);
  EXPECT_EQ(after.config, "new");
  EXPECT_EQ(after.keyframes, 0u);
  EXPECT_EQ(after.frames, 0u);
  EXPECT_EQ(f.store.pending_scans(s.id, 10).size(), 1u) << "the pipeline starts over from the inbox";

  const auto lost = f.store.create_session(m.id, session_named("lost"));
  f.store.put_scan(lost.id, Scan{0, 0.0, random_cloud(100, 1)});
  f.store.transition(lost.id, SessionState::kProcessing);
  f.store.transition(lost.id, SessionState::kDone);
  const auto refused = failure_of([&] { f.store.reprocess_session(lost.id, "new"); });
  EXPECT_EQ(refused.code, StoreErrc::kConflict);
  EXPECT_NE(refused.message.find("keep_raw"), std::string::npos) << refused.message;
}
