#include <gtest/gtest.h>
#include <algorithm>
#include <cmath>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::GpsFix;
using artslam::ImuSample;
using artslam::Scan;
using artslam::SeqRange;
using artslam::storage::MapStore;
using artslam::storage::SessionState;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

namespace {

struct Fixture : artslam::test::EngineStore {
  artslam::storage::SessionId session = 0;
  explicit Fixture(artslam::test::Engine engine) : EngineStore(engine) {
    session = store.create_session(store.create_map("m").id, session_named("s")).id;
  }
};

}  // namespace

ARTSLAM_STORE_SUITE(ScanInbox);
ARTSLAM_STORE_SUITE(SensorRecords);

TEST_P(ScanInbox, PutIsIdempotentAndTheFirstCopyStands) {
  Fixture f(GetParam());
  const auto first = random_cloud(500, 1);
  EXPECT_TRUE(f.store.put_scan(f.session, Scan{7, 0.7, first}));
  EXPECT_FALSE(f.store.put_scan(f.session, Scan{7, 0.7, first}));            // a retried upload
  EXPECT_FALSE(f.store.put_scan(f.session, Scan{7, 9.9, random_cloud(10, 2)}));  // a different body: not stored
  const auto s = f.store.get_session(f.session);
  EXPECT_EQ(s.scans_received, 1u);
  EXPECT_EQ(s.scans_in_inbox, 1u);
  const auto back = f.store.get_scan(f.session, 7);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->seq, 7u);
  EXPECT_DOUBLE_EQ(back->stamp, 0.7);
  EXPECT_EQ(back->cloud->size(), 500u);
  EXPECT_FALSE(f.store.get_scan(f.session, 8));
}

TEST_P(ScanInbox, RawCloudsComeBackWithinHalfAMillimetre) {
  Fixture f(GetParam());
  const auto cloud = random_cloud(300, 3, 60.0);
  f.store.put_scan(f.session, Scan{0, 0.0, cloud});
  const auto back = f.store.get_scan(f.session, 0)->cloud;
  ASSERT_EQ(back->size(), cloud->size());
  // Every original point has its decoded twin (the codec reorders).
  for (const auto& p : cloud->points) {
    float best = 1e9f;
    for (const auto& q : back->points) best = std::min(best, (p - q).cwiseAbs().maxCoeff());
    ASSERT_LE(best, 0.0005f + 1e-5f);
  }
}

TEST_P(ScanInbox, MissingSeqsAreTheGapsUpToTheExpectedCountAsPagedRanges) {
  Fixture f(GetParam());
  for (std::uint64_t seq : {0, 1, 3, 6}) f.store.put_scan(f.session, Scan{seq, 0.1 * static_cast<double>(seq), random_cloud(10, seq)});
  auto m = f.store.missing_scans(f.session);
  EXPECT_EQ(m.count, 3u);
  EXPECT_EQ(m.ranges, (std::vector<SeqRange>{{2, 2}, {4, 5}}));
  EXPECT_EQ(m.highest_received, 6u);
  EXPECT_FALSE(m.more);
  f.store.set_expected_scans(f.session, 9);
  m = f.store.missing_scans(f.session);
  EXPECT_EQ(m.count, 5u);
  EXPECT_EQ(m.ranges, (std::vector<SeqRange>{{2, 2}, {4, 5}, {7, 8}}));
  // A page: from seq 5, one range; the next page from after it.
  m = f.store.missing_scans(f.session, 5, 1);
  EXPECT_EQ(m.count, 5u);
  EXPECT_EQ(m.ranges, (std::vector<SeqRange>{{5, 5}}));
  EXPECT_TRUE(m.more);
  m = f.store.missing_scans(f.session, 6, 1);
  EXPECT_EQ(m.ranges, (std::vector<SeqRange>{{7, 8}}));
  EXPECT_FALSE(m.more);
  // Issue 14, item 1: a session expecting 10^8 scans and holding four is one range, not 10^8 seqs.
  f.store.set_expected_scans(f.session, 100'000'000);
  m = f.store.missing_scans(f.session);
  EXPECT_EQ(m.count, 100'000'000u - 4u);
  EXPECT_EQ(m.ranges.back(), (SeqRange{7, 99'999'999}));
}

TEST_P(ScanInbox, PendingScansAreThoseWithoutAPoseInOrder) {
  Fixture f(GetParam());
  for (std::uint64_t seq : {4, 0, 2, 1, 3}) f.store.put_scan(f.session, Scan{seq, 0.1 * static_cast<double>(seq), random_cloud(10, seq)});
  std::vector<artslam::FramePose> done(2);
  done[0].seq = 0;
  done[1].seq = 1;
  f.store.put_frame_poses(f.session, done);
  const auto pending = f.store.pending_scans(f.session, 2);
  ASSERT_EQ(pending.size(), 2u);
  EXPECT_EQ(pending[0].seq, 2u);
  EXPECT_EQ(pending[1].seq, 3u);
  EXPECT_EQ(f.store.pending_scans(f.session, 100).size(), 3u);
  // Processed scans are received: not missing even once the inbox is emptied.
  f.store.transition(f.session, SessionState::kProcessing);
  EXPECT_TRUE(f.store.missing_scans(f.session).empty());
  EXPECT_TRUE(f.store.missing_scans(f.session).ranges.empty());
}

TEST_P(ScanInbox, NewScansOnlyWhileReceiving) {
  Fixture f(GetParam());
  f.store.put_scan(f.session, Scan{0, 0.0, random_cloud(10, 1)});
  f.store.transition(f.session, SessionState::kProcessing);
  EXPECT_FALSE(f.store.put_scan(f.session, Scan{0, 0.0, random_cloud(10, 1)})) << "a late retry is still fine";
  const auto late = failure_of([&] { f.store.put_scan(f.session, Scan{1, 0.1, random_cloud(10, 1)}); });
  EXPECT_EQ(late.code, StoreErrc::kConflict);
  EXPECT_NE(late.message.find("processing"), std::string::npos) << late.message;
  EXPECT_EQ(failure_of([&] { f.store.put_scan(999, Scan{0, 0.0, random_cloud(10, 1)}); }).code, StoreErrc::kNotFound);
}

TEST_P(ScanInbox, AnEmptyScanIsStoredToo) {
  Fixture f(GetParam());
  EXPECT_TRUE(f.store.put_scan(f.session, Scan{0, 0.0, nullptr}));
  EXPECT_TRUE(f.store.get_scan(f.session, 0)->cloud->empty());
}

TEST_P(SensorRecords, GpsAndImuBatchesAreIdempotentPerStamp) {
  Fixture f(GetParam());
  std::vector<GpsFix> fixes(3);
  for (int i = 0; i < 3; ++i) {
    fixes[i].stamp = i;
    fixes[i].latitude = 45.0 + 1e-5 * i;
    fixes[i].longitude = 9.0;
    fixes[i].altitude = 120.0;
    fixes[i].covariance = Eigen::Matrix3d::Identity() * (i + 1);
    fixes[i].status = artslam::GpsStatus::kRtkFixed;
    fixes[i].satellites = 10 + i;
  }
  EXPECT_EQ(f.store.put_gps(f.session, fixes), 3u);
  EXPECT_EQ(f.store.put_gps(f.session, fixes), 0u);  // re-sent
  const auto gps = f.store.get_gps(f.session);
  ASSERT_EQ(gps.size(), 3u);
  EXPECT_DOUBLE_EQ(gps[2].latitude, 45.00002);
  EXPECT_EQ(gps[2].covariance, Eigen::Matrix3d::Identity() * 3);
  EXPECT_EQ(gps[2].status, artslam::GpsStatus::kRtkFixed);
  EXPECT_EQ(gps[1].satellites, 11);

  std::vector<ImuSample> imu(2);
  imu[0].stamp = 0.01;
  imu[0].linear_acceleration = {0.1, 0.2, 9.8};
  imu[1].stamp = 0.02;
  imu[1].angular_velocity = {0.0, 0.0, 0.5};
  imu[1].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  EXPECT_EQ(f.store.put_imu(f.session, imu), 2u);
  EXPECT_EQ(f.store.put_imu(f.session, imu), 0u);
  const auto back = f.store.get_imu(f.session);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].linear_acceleration, imu[0].linear_acceleration);
  EXPECT_FALSE(back[0].orientation);
  ASSERT_TRUE(back[1].orientation);
  EXPECT_TRUE(back[1].orientation->isApprox(*imu[1].orientation));
  EXPECT_EQ(f.store.get_session(f.session).gps_fixes, 3u);
  EXPECT_EQ(f.store.get_session(f.session).imu_samples, 2u);
}

// Numbers come back bit for bit (PostgreSQL gets them as text: the shortest text that reads back the same).
TEST_P(SensorRecords, DoublesRoundTripExactly) {
  Fixture f(GetParam());
  const std::vector<double> values{1.0 / 3.0, 45.47812345678901, -9.227000000000001, 1e-300, 6.02214076e23,
                                   0.1 + 0.2, 1234567890.123456789};
  std::vector<GpsFix> fixes;
  for (std::size_t i = 0; i < values.size(); ++i) {
    GpsFix g;
    g.stamp = values[i] + static_cast<double>(i);
    g.latitude = std::fmod(values[i], 90.0);
    g.longitude = -std::fmod(values[i], 180.0);
    g.altitude = values[i];
    fixes.push_back(g);
  }
  f.store.put_gps(f.session, fixes);
  auto back = f.store.get_gps(f.session);
  ASSERT_EQ(back.size(), fixes.size());
  std::sort(fixes.begin(), fixes.end(), [](const GpsFix& a, const GpsFix& b) { return a.stamp < b.stamp; });
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(back[i].stamp, fixes[i].stamp);
    EXPECT_EQ(back[i].latitude, fixes[i].latitude);
    EXPECT_EQ(back[i].longitude, fixes[i].longitude);
    EXPECT_EQ(back[i].altitude, fixes[i].altitude);
  }
}
