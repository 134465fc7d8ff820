#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "core/temp_dir.hpp"
#include "storage/sqlite_map_store.hpp"
#include "store_helpers.hpp"

using artslam::Scan;
using artslam::storage::BBox;
using artslam::storage::MapStore;
using artslam::test::keyframe_record;
using artslam::test::pose_xyz_yaw;
using artslam::test::random_cloud;
using artslam::test::session_named;
using artslam::test::TempDir;

// Two writer threads (uploads and pipeline results) and two reader threads (region queries, status) on one
// store, as the HTTP server will use it: no errors, readers see counts only grow, and every write lands.
ARTSLAM_STORE_SUITE(Concurrency);

TEST_P(Concurrency, WritersAndReadersShareOneStore) {
  artslam::test::EngineStore es(GetParam());
  MapStore& store = es.store;
  const auto map = store.create_map("m");
  const auto uploads = store.create_session(map.id, session_named("uploads"));
  const auto results = store.create_session(map.id, session_named("results"));
  constexpr std::uint64_t kScans = 60, kKeyframes = 40;
  std::atomic<bool> writing{true};
  std::atomic<int> errors{0};
  std::string first_error;
  std::mutex error_mutex;
  auto guard = [&](auto&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      std::lock_guard lock(error_mutex);
      if (errors++ == 0) first_error = e.what();
    }
  };

  // The writers start once both readers have read once (a reader's first connection may take longer than
  // all the writes: PostgreSQL's writers run at once).
  std::atomic<int> readers_ready{0};
  const auto wait_for_readers = [&] {
    while (readers_ready.load() < 2 && errors.load() == 0) std::this_thread::yield();
  };
  std::thread scan_writer([&] {
    wait_for_readers();
    guard([&] {
      for (std::uint64_t i = 0; i < kScans; ++i) store.put_scan(uploads.id, Scan{i, 0.1 * static_cast<double>(i), random_cloud(500, i)});
    });
  });
  std::thread result_writer([&] {
    wait_for_readers();
    guard([&] {
      for (std::uint64_t i = 0; i < kKeyframes; ++i)
        store.put_keyframes(results.id, std::vector{keyframe_record(i, pose_xyz_yaw(2.0 * static_cast<double>(i), 0, 0, 0),
                                                                    random_cloud(300, 1000 + i, 3.0))});
    });
  });
  std::vector<std::thread> readers;
  std::atomic<int> reads{0};
  for (int r = 0; r < 2; ++r)
    readers.emplace_back([&] {
      guard([&] {
        std::size_t last_hits = 0;
        std::uint64_t last_scans = 0;
        while (writing) {
          const auto hits = store.keyframes_in_box(map.id, BBox::xy(-10, -10, 1000, 10)).size();
          const auto scans = store.get_session(uploads.id).scans_received;
          if (hits < last_hits || scans < last_scans) throw std::runtime_error("a reader saw the store go back");
          last_hits = hits, last_scans = scans;
          store.points_in_box(map.id, BBox::xy(0, -5, 20, 5));
          if (++reads <= 2) ++readers_ready;
        }
      });
    });
  scan_writer.join();
  result_writer.join();
  writing = false;
  for (auto& t : readers) t.join();
  EXPECT_EQ(errors.load(), 0) << first_error;
  EXPECT_GT(reads.load(), 2);
  EXPECT_EQ(store.get_session(uploads.id).scans_received, kScans);
  EXPECT_EQ(store.get_session(results.id).keyframes, kKeyframes);
  EXPECT_EQ(store.keyframes_in_box(map.id, BBox::xy(-10, -10, 1000, 10)).size(), kKeyframes);
  EXPECT_EQ(store.integrity_check(), "ok");
}

// Two stores (processes, in effect) on one database: SQLite's second writer waits for the first's, PostgreSQL's
// write at once; none fails.
TEST_P(Concurrency, TwoConnectionsOnOneFileTakeTurns) {
  artslam::test::StoreLocation location(GetParam());
  auto store_a = location.open(), store_b = location.open();
  MapStore &a = *store_a, &b = *store_b;
  const auto map = a.create_map("m");
  const auto sa = a.create_session(map.id, session_named("a"));
  const auto sb = b.create_session(map.id, session_named("b"));
  std::thread ta([&] { for (std::uint64_t i = 0; i < 30; ++i) a.put_scan(sa.id, Scan{i, 0.0, random_cloud(200, i)}); });
  std::thread tb([&] { for (std::uint64_t i = 0; i < 30; ++i) b.put_scan(sb.id, Scan{i, 0.0, random_cloud(200, i)}); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.get_session(sb.id).scans_received, 30u);
  EXPECT_EQ(b.get_session(sa.id).scans_received, 30u);
}
