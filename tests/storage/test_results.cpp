#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::FramePose;
using artslam::storage::EdgeRecord;
using artslam::storage::EdgeType;
using artslam::storage::KeyframePose;
using artslam::storage::KeyframeRecord;
using artslam::storage::MapStore;
using artslam::storage::ResultBatch;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

struct Fixture : artslam::test::EngineStore {
  artslam::storage::MapId map = 0;
  artslam::storage::SessionId session = 0;
  explicit Fixture(artslam::test::Engine engine) : EngineStore(engine) {
    map = store.create_map("m").id;
    session = store.create_session(map, session_named("s")).id;
  }
  // Rows of the spatial index (SQLite's R*Tree, PostgreSQL's GiST-indexed table).
  std::size_t index_rows() const {
    auto db = location.raw_connection();
    auto q = db->cached("SELECT count(*) FROM keyframe_bounds");
    return q->step() ? static_cast<std::size_t>(q->column_int(0)) : 0;
  }
};

}  // namespace

ARTSLAM_STORE_SUITE(Keyframes);
ARTSLAM_STORE_SUITE(Edges);
ARTSLAM_STORE_SUITE(FramePoses);
ARTSLAM_STORE_SUITE(FrontEndState);
ARTSLAM_STORE_SUITE(Results);

TEST_P(Keyframes, EveryFieldRoundTrips) {
  Fixture f(GetParam());
  auto record = keyframe_record(3, pose_xyz_yaw(10, -4, 1, 0.7), random_cloud(1500, 9, 30.0));
  auto kf = std::make_shared<artslam::Keyframe>(*record.keyframe);
  kf->floor = artslam::FloorCoeffs{kf->stamp, kf->scan_seq, Eigen::Vector4d(0.01, -0.02, 0.9997, 1.71)};
  artslam::ImuSample imu;
  imu.stamp = 1.23;
  imu.linear_acceleration = {0.1, 0.2, 9.81};
  imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  kf->imu = imu;
  record.keyframe = kf;
  record.optimized = pose_xyz_yaw(10.5, -4.25, 1.1, 0.71);
  artslam::ScanContextConfig sc_config;
  record.scan_context =
      std::make_shared<const artslam::ScanContext>(artslam::make_scan_context(*kf->cloud, sc_config, 1.73));
  f.store.put_keyframes(f.session, std::vector{record});

  const auto back = f.store.get_keyframe(f.session, 3);
  ASSERT_TRUE(back);
  const auto& k = *back->keyframe;
  EXPECT_EQ(k.id, 3u);
  EXPECT_EQ(k.scan_seq, kf->scan_seq);
  EXPECT_EQ(k.stamp, kf->stamp);
  EXPECT_EQ(k.accum_distance, kf->accum_distance);
  EXPECT_EQ(k.odom.matrix(), kf->odom.matrix()) << "poses are stored bit for bit";
  EXPECT_EQ(back->optimized.matrix(), record.optimized.matrix());
  ASSERT_TRUE(k.floor);
  EXPECT_EQ(k.floor->coeffs, kf->floor->coeffs);
  ASSERT_TRUE(k.imu && k.imu->orientation);
  EXPECT_EQ(k.imu->linear_acceleration, imu.linear_acceleration);
  EXPECT_EQ(k.imu->orientation->coeffs(), imu.orientation->coeffs());
  ASSERT_TRUE(back->scan_context);
  EXPECT_EQ(back->scan_context->bins, record.scan_context->bins);
  EXPECT_EQ(back->scan_context->ring_key, record.scan_context->ring_key);
  ASSERT_EQ(k.cloud->size(), 1500u);
  EXPECT_TRUE(k.cloud->has_intensity());
  EXPECT_FALSE(f.store.get_keyframe(f.session, 4));

  const auto list = f.store.list_keyframes(f.session);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].points, 1500u);
  ASSERT_TRUE(list[0].floor);
  // The map-frame box holds every decoded point under the optimised pose.
  for (const auto& p : k.cloud->points) ASSERT_TRUE(list[0].bounds.contains(back->optimized * p.cast<double>()));
}

TEST_P(Keyframes, PuttingAgainOverwritesOneRow) {
  Fixture f(GetParam());
  f.store.put_keyframes(f.session, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), random_cloud(100, 1, 5.0))});
  f.store.put_keyframes(f.session, std::vector{keyframe_record(0, pose_xyz_yaw(100, 0, 0, 0), random_cloud(200, 2, 5.0))});
  const auto list = f.store.list_keyframes(f.session);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].points, 200u);
  EXPECT_EQ(f.index_rows(), 1u);
  EXPECT_TRUE(f.store.keyframes_in_box(f.map, artslam::storage::BBox::xy(90, -10, 110, 10)).size() == 1);
  EXPECT_TRUE(f.store.keyframes_in_box(f.map, artslam::storage::BBox::xy(-10, -10, 10, 10)).empty());
}

TEST_P(Keyframes, OptimisedPosesMoveTheirBoundsAndUnknownIdsChangeNothing) {
  Fixture f(GetParam());
  std::vector<KeyframeRecord> kfs;
  for (std::uint64_t i = 0; i < 3; ++i)
    kfs.push_back(keyframe_record(i, pose_xyz_yaw(20.0 * static_cast<double>(i), 0, 0, 0), random_cloud(100, i, 2.0)));
  f.store.put_keyframes(f.session, kfs);
  const auto box = artslam::storage::BBox::xy(495, -5, 505, 5);
  EXPECT_TRUE(f.store.keyframes_in_box(f.map, box).empty());
  f.store.update_optimized_poses(f.session, std::vector{KeyframePose{1, pose_xyz_yaw(500, 0, 0, 0)}});
  const auto hits = f.store.keyframes_in_box(f.map, box);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].id, 1u);
  EXPECT_EQ(hits[0].odom.translation().x(), 20.0) << "the odometry pose is not touched";
  // A batch naming an unknown keyframe fails as a whole.
  const auto bad = failure_of([&] {
    f.store.update_optimized_poses(f.session, std::vector{KeyframePose{0, pose_xyz_yaw(500, 0, 0, 0)},
                                                          KeyframePose{77, pose_xyz_yaw(0, 0, 0, 0)}});
  });
  EXPECT_EQ(bad.code, StoreErrc::kNotFound);
  EXPECT_NE(bad.message.find("keyframe 77"), std::string::npos) << bad.message;
  EXPECT_EQ(f.store.keyframes_in_box(f.map, box).size(), 1u) << "keyframe 0 must not have moved";
  Eigen::Isometry3d nan = Eigen::Isometry3d::Identity();
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(failure_of([&] { f.store.update_optimized_poses(f.session, std::vector{KeyframePose{0, nan}}); }).code,
            StoreErrc::kInvalid);
}

TEST_P(Edges, RoundTripUpsertAndEndpointsMustExist) {
  Fixture f(GetParam());
  std::vector<KeyframeRecord> kfs;
  for (std::uint64_t i = 0; i < 3; ++i) kfs.push_back(keyframe_record(i, pose_xyz_yaw(5.0 * i, 0, 0, 0), random_cloud(10, i)));
  f.store.put_keyframes(f.session, kfs);
  artslam::LoopClosure loop;
  loop.from = 0;
  loop.to = 2;
  loop.relative = pose_xyz_yaw(9.9, 0.1, 0, 0.01);
  loop.information = artslam::Matrix6d::Identity() * 50;
  loop.fitness = 0.12;
  EdgeRecord gps;
  gps.kind = EdgeType::kGps;
  gps.from = 1;
  gps.measurement = {5.0, 0.2, -0.1};
  gps.information = Eigen::Matrix3d::Identity() * 0.16;
  std::vector<EdgeRecord> edges{
      artslam::storage::relative_edge(EdgeType::kOdometry, 0, 1, pose_xyz_yaw(5, 0, 0, 0), artslam::Matrix6d::Identity()),
      artslam::storage::loop_edge(loop), gps};
  f.store.put_edges(f.session, edges);
  edges[1].fitness = 0.5;  // the same loop again, refined
  f.store.put_edges(f.session, std::vector{edges[1]});
  const auto back = f.store.get_edges(f.session);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[1].kind, EdgeType::kLoop);
  EXPECT_EQ(back[1].fitness, 0.5);
  EXPECT_EQ(artslam::storage::relative_pose(back[1]).matrix(), loop.relative.matrix());
  EXPECT_EQ(back[1].information, loop.information);
  EXPECT_FALSE(back[2].to);
  EXPECT_EQ(back[2].measurement, gps.measurement);
  EXPECT_EQ(f.store.get_session(f.session).loops, 1u);
  EXPECT_EQ(failure_of([&] { artslam::storage::relative_pose(back[2]); }).code, StoreErrc::kInvalid);

  const auto dangling = failure_of([&] {
    f.store.put_edges(f.session, std::vector{artslam::storage::relative_edge(EdgeType::kLoop, 0, 9, pose_xyz_yaw(0, 0, 0, 0),
                                                                              artslam::Matrix6d::Identity())});
  });
  EXPECT_EQ(dangling.code, StoreErrc::kNotFound);
  EXPECT_NE(dangling.message.find("not a stored keyframe"), std::string::npos) << dangling.message;
}

TEST_P(FramePoses, RoundTripWithFlags) {
  Fixture f(GetParam());
  std::vector<FramePose> frames(3);
  for (std::uint64_t i = 0; i < 3; ++i) {
    frames[i].seq = i;
    frames[i].stamp = 0.1 * static_cast<double>(i);
    frames[i].pose = pose_xyz_yaw(static_cast<double>(i), 0, 0, 0.01 * static_cast<double>(i));
  }
  frames[0].keyframe = true;
  frames[1].matched = true;
  frames[1].fitness = 0.04;
  frames[2].degraded = true;
  frames[2].degraded_reason = "fitness 3.1 above 2";
  frames[2].keyframe_id = 0;
  f.store.put_frame_poses(f.session, frames);
  const auto back = f.store.get_frame_poses(f.session);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_TRUE(back[0].keyframe && !back[0].matched);
  EXPECT_TRUE(std::isnan(back[0].fitness));
  EXPECT_EQ(back[1].fitness, 0.04);
  EXPECT_TRUE(back[2].degraded);
  EXPECT_EQ(back[2].degraded_reason, "fitness 3.1 above 2");
  EXPECT_EQ(back[2].pose.matrix(), frames[2].pose.matrix());
}

TEST_P(FrontEndState, SaveReplacesAndLoads) {
  Fixture f(GetParam());
  EXPECT_FALSE(f.store.load_frontend_state(f.session));
  f.store.save_frontend_state(f.session, {5, {1, 2, 3}});
  f.store.save_frontend_state(f.session, {9, {4, 5}});
  const auto s = f.store.load_frontend_state(f.session);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->last_seq, 9u);
  EXPECT_EQ(s->bytes, (std::vector<std::uint8_t>{4, 5}));
  EXPECT_GT(s->saved_at, 1.6e9);
  f.store.save_frontend_state(f.session, {std::nullopt, {}});
  EXPECT_TRUE(f.store.load_frontend_state(f.session)->bytes.empty());
}

TEST_P(Results, ABatchIsAllOrNothing) {
  Fixture f(GetParam());
  ResultBatch batch;
  batch.keyframes.push_back(keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), random_cloud(50, 1)));
  batch.frames.resize(1);
  batch.frontend = artslam::storage::FrontEndState{0, {42}};
  batch.edges.push_back(artslam::storage::relative_edge(EdgeType::kOdometry, 0, 1, pose_xyz_yaw(0, 0, 0, 0),
                                                         artslam::Matrix6d::Identity()));  // keyframe 1 is not in it
  EXPECT_TRUE(failure_of([&] { f.store.put_results(f.session, batch); }).thrown);
  const auto s = f.store.get_session(f.session);
  EXPECT_EQ(s.keyframes, 0u);
  EXPECT_EQ(s.frames, 0u);
  EXPECT_FALSE(f.store.load_frontend_state(f.session));
  EXPECT_EQ(f.index_rows(), 0u);
  batch.edges.clear();
  f.store.put_results(f.session, batch);
  EXPECT_EQ(f.store.get_session(f.session).keyframes, 1u);
  EXPECT_EQ(f.store.load_frontend_state(f.session)->bytes, std::vector<std::uint8_t>{42});
}

TEST_P(Results, ScansFollowTheirKeyframeIntoTheMapFrame) {
  Fixture f(GetParam());
  auto kf = keyframe_record(0, pose_xyz_yaw(10, 0, 0, 0), random_cloud(10, 1));
  kf.optimized = pose_xyz_yaw(10, 2, 0, 0.1);  // the graph moved it
  f.store.put_keyframes(f.session, std::vector{kf});
  std::vector<FramePose> frames(2);
  frames[0].seq = 0, frames[0].pose = pose_xyz_yaw(10, 0, 0, 0), frames[0].keyframe_id = 0;
  frames[1].seq = 1, frames[1].pose = pose_xyz_yaw(12, 0, 0, 0), frames[1].keyframe_id = 0;
  f.store.put_frame_poses(f.session, frames);
  const auto optimized = f.store.optimized_frame_poses(f.session);
  ASSERT_EQ(optimized.size(), 2u);
  EXPECT_TRUE(optimized[0].pose.isApprox(kf.optimized, 1e-12));
  const Eigen::Isometry3d expected = kf.optimized * pose_xyz_yaw(2, 0, 0, 0);
  EXPECT_TRUE(optimized[1].pose.isApprox(expected, 1e-12));
}

TEST_P(Results, ADoneSessionsResultsAreFinal) {
  Fixture f(GetParam());
  f.store.transition(f.session, artslam::storage::SessionState::kProcessing);
  f.store.put_keyframes(f.session, std::vector{keyframe_record(0, pose_xyz_yaw(0, 0, 0, 0), random_cloud(10, 1))});
  f.store.transition(f.session, artslam::storage::SessionState::kDone);
  const auto late = failure_of([&] {
    f.store.put_keyframes(f.session, std::vector{keyframe_record(1, pose_xyz_yaw(0, 0, 0, 0), random_cloud(10, 1))});
  });
  EXPECT_EQ(late.code, StoreErrc::kConflict);
  EXPECT_NE(late.message.find("final"), std::string::npos) << late.message;
  EXPECT_EQ(f.store.get_session(f.session).keyframes, 1u);
}
