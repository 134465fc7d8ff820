#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "store_helpers.hpp"

using artslam::storage::MapStore;
using artslam::storage::SessionState;
using artslam::storage::StoreErrc;
using artslam::test::failure_of;
using artslam::test::session_named;

ARTSLAM_STORE_SUITE(Leases);

TEST_P(Leases, OneOwnerAtATimeRenewalsAreQuietAndReleasesFreeTheSession) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto s = store.create_session(store.create_map("m").id, session_named("s")).id;
  EXPECT_FALSE(store.session_lease(s));
  EXPECT_TRUE(store.claim_session(s, "a", 30));
  EXPECT_FALSE(store.claim_session(s, "b", 30)) << "a's lease runs";
  const auto first = *store.session_lease(s);
  EXPECT_EQ(first.owner, "a");
  EXPECT_NEAR(first.expires_at - first.claimed_at, 30.0, 0.5);
  EXPECT_TRUE(store.claim_session(s, "a", 30)) << "a renewal";
  EXPECT_EQ(store.session_lease(s)->claimed_at, first.claimed_at) << "a renewal keeps the claim's time";
  EXPECT_FALSE(store.release_session(s, "b")) << "only the owner releases";
  EXPECT_TRUE(store.release_session(s, "a"));
  EXPECT_FALSE(store.session_lease(s));
  EXPECT_TRUE(store.claim_session(s, "b", 30));

  const auto log = store.lease_log(s);
  ASSERT_EQ(log.size(), 3u) << "claim a, release a, claim b: the renewal is not logged";
  EXPECT_EQ(log[0].owner, "a");
  EXPECT_EQ(log[0].event, "claim");
  EXPECT_EQ(log[0].previous_owner, "");
  EXPECT_EQ(log[1].event, "release");
  EXPECT_EQ(log[2].owner, "b");
  EXPECT_EQ(log[2].previous_owner, "") << "a released: nobody's lease was replaced";
  EXPECT_LE(log[0].at, log[1].at);
  EXPECT_LE(log[1].at, log[2].at);

  EXPECT_EQ(failure_of([&] { store.claim_session(s, "", 30); }).code, StoreErrc::kInvalid);
  EXPECT_EQ(failure_of([&] { store.claim_session(s, "a", 0); }).code, StoreErrc::kInvalid);
  EXPECT_EQ(failure_of([&] { store.claim_session(999, "a", 30); }).code, StoreErrc::kNotFound);
}

TEST_P(Leases, AnExpiredLeaseIsTakenOverAndTheLogSaysFromWhom) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto s = store.create_session(store.create_map("m").id, session_named("s")).id;
  store.put_scan(s, artslam::Scan{0, 0.0, artslam::test::random_cloud(10, 1)});  // work to take over
  ASSERT_TRUE(store.claim_session(s, "dead", 1.5));  // long enough that a busy machine sees it held first
  EXPECT_EQ(store.unclaimed_sessions(), std::vector<artslam::storage::SessionId>{}) << "held";
  std::this_thread::sleep_for(std::chrono::milliseconds(1800));
  EXPECT_EQ(store.unclaimed_sessions(), std::vector<artslam::storage::SessionId>{s}) << "expired: claimable";
  EXPECT_TRUE(store.claim_session(s, "heir", 30));
  const auto log = store.lease_log(s);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].owner, "heir");
  EXPECT_EQ(log[1].previous_owner, "dead");
  EXPECT_LE(log[1].previous_expires_at, log[1].at) << "taken over only once it ran out";
  EXPECT_FALSE(store.claim_session(s, "dead", 30)) << "the old owner, back, finds it taken";
}

TEST_P(Leases, OnlyUnfinishedSessionsWithWorkAreClaimable) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto map = store.create_map("m").id;
  const auto receiving = store.create_session(map, session_named("r")).id;
  const auto waiting = store.create_session(map, session_named("w")).id;  // every scan it has is processed
  store.put_scan(receiving, artslam::Scan{0, 0.0, artslam::test::random_cloud(10, 1)});
  store.put_scan(waiting, artslam::Scan{0, 0.0, artslam::test::random_cloud(10, 2)});
  artslam::storage::ResultBatch processed;
  processed.frames.resize(1);
  store.put_results(waiting, processed);
  const auto processing = store.create_session(map, session_named("p")).id;
  const auto done = store.create_session(map, session_named("d")).id;
  store.transition(processing, SessionState::kProcessing);
  store.transition(done, SessionState::kProcessing);
  store.transition(done, SessionState::kDone);
  EXPECT_EQ(store.unclaimed_sessions(), (std::vector<artslam::storage::SessionId>{receiving, processing}));
  EXPECT_FALSE(store.claim_session(done, "a", 30)) << "nothing to process";
  store.delete_session(receiving);
  EXPECT_EQ(store.unclaimed_sessions(), (std::vector<artslam::storage::SessionId>{processing}));
}

// Processes racing for sessions (two stores on one database, four threads each): every round has exactly
// one winner.
TEST_P(Leases, RacingClaimsHaveOneWinner) {
  artslam::test::StoreLocation location(GetParam());
  auto first = location.open(), second = location.open();
  const auto map = first->create_map("m").id;
  constexpr int kRounds = 12, kThreads = 8;
  for (int round = 0; round < kRounds; ++round) {
    const auto s = first->create_session(map, session_named("s" + std::to_string(round))).id;
    std::atomic<int> winners{0}, errors{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        MapStore& store = t % 2 ? *second : *first;
        try {
          winners += store.claim_session(s, "owner-" + std::to_string(t), 30);
        } catch (const std::exception&) {
          ++errors;
        }
      });
    for (auto& t : threads) t.join();
    EXPECT_EQ(winners.load(), 1) << "round " << round;
    EXPECT_EQ(errors.load(), 0) << "round " << round;
    EXPECT_EQ(first->lease_log(s).size(), 1u);
  }
}

// A fenced write lands only while its owner's lease runs: a process that lost the session writes nothing.
TEST_P(Leases, FencedResultsNeedTheWritersLiveLease) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto s = store.create_session(store.create_map("m").id, session_named("s")).id;
  artslam::storage::ResultBatch batch;
  batch.lease_owner = "a";
  batch.frames.resize(1);
  const auto unleased = failure_of([&] { store.put_results(s, batch); });
  EXPECT_EQ(unleased.code, StoreErrc::kLeaseLost);
  EXPECT_NE(unleased.message.find("nobody holds it"), std::string::npos) << unleased.message;
  ASSERT_TRUE(store.claim_session(s, "a", 1.5));
  store.put_results(s, batch);
  EXPECT_EQ(store.get_session(s).frames, 1u);

  std::this_thread::sleep_for(std::chrono::milliseconds(1800));  // a's lease runs out ...
  ASSERT_TRUE(store.claim_session(s, "b", 30));                 // ... and b takes the session
  batch.frames[0].seq = 1;
  const auto stale = failure_of([&] { store.put_results(s, batch); });
  EXPECT_EQ(stale.code, StoreErrc::kLeaseLost);
  EXPECT_NE(stale.message.find("held by b"), std::string::npos) << stale.message;
  EXPECT_EQ(store.get_session(s).frames, 1u) << "nothing of the stale batch was written";
  batch.lease_owner = "b";
  store.put_results(s, batch);
  EXPECT_EQ(store.get_session(s).frames, 2u);
}
