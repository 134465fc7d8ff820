#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sqlite3.h>
#include <thread>

#include "api/bodies.hpp"
#include "api/client.hpp"
#include "api/errors.hpp"
#include "app_harness.hpp"
#include "core/temp_dir.hpp"
#include "http_headers.hpp"

// Uploads into the real server with the fake pipeline: idempotent scans, back-pressure without loss,
// several sessions at once, and a restart that resumes every unfinished session.

using namespace artslam;
using artslam::test::AppHarness;
using artslam::test::bearer;
using artslam::test::FakeRunnerControl;
using artslam::test::kWriteToken;
using artslam::test::TempDir;
using ::testing::HasSubstr;

namespace {

std::string kitti_body(std::size_t points, float x0) {
  std::string body(16 * points, '\0');
  for (std::size_t i = 0; i < points; ++i) {
    const float rec[4] = {x0 + static_cast<float>(i), 1.f, 2.f, 0.5f};
    std::memcpy(body.data() + 16 * i, rec, 16);
  }
  return body;
}

api::ApiClient client_for(const AppHarness& h, int* retries = nullptr) {
  api::ClientOptions o;
  o.url = h.url();
  o.token = kWriteToken;
  o.retry_budget_s = 30;
  if (retries) o.on_retry = [retries](const std::string&, double) { ++*retries; };
  return api::ApiClient(o);
}

api::SessionStatus make_session(api::ApiClient& c, const std::string& map, const std::string& name,
                                std::optional<std::uint64_t> expected = {}) {
  c.ensure_map(map);
  api::CreateSessionRequest r;
  r.name = name;
  r.expected_scans = expected;
  return c.ensure_session(map, r);
}

// Polls until `done` holds (the workers run in their own threads), at most 20 s.
template <class F>
bool eventually(F done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST(ServerUploads, ThePutOfASeqAlreadyStoredStoresNothingAndSaysSo) {
  TempDir dir;
  FakeRunnerControl control;
  control.paused = true;
  AppHarness h(test::test_config(dir / "store.db"), control);
  auto c = client_for(h);
  const auto s = make_session(c, "town", "drive");
  EXPECT_TRUE(c.put_scan("town", "drive", 3, 0.3, kitti_body(5, 0.f), api::CloudFormat::kKittiBin).stored);
  EXPECT_FALSE(c.put_scan("town", "drive", 3, 0.3, kitti_body(7, 100.f), api::CloudFormat::kKittiBin).stored);
  const auto info = h.store().get_session(s.id);
  EXPECT_EQ(info.scans_received, 1u);
  const auto scan = h.store().get_scan(s.id, 3);
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan->cloud->size(), 5u);  // the first copy stands
  EXPECT_NEAR(scan->cloud->points[0].x(), 0.f, 1e-3f);
  httplib::Client raw("127.0.0.1", h.app().port());
  EXPECT_THAT(raw.Get("/metrics")->body, HasSubstr("artslam_scans_repeated_total 1"));
  // The inventory lists what a resumed upload must still send.
  const auto inv = c.scan_inventory("town", "drive");
  EXPECT_EQ(inv.received, 1u);
  EXPECT_EQ(inv.missing, (std::vector<SeqRange>{{0, 2}}));
  EXPECT_EQ(inv.missing_count, 3u);
}

TEST(ServerUploads, ASlowPipelineGetsBackPressureAndNoUploadIsLost) {
  TempDir dir;
  FakeRunnerControl control;
  control.paused = true;
  auto config = test::test_config(dir / "store.db");
  config.limits.max_pending_scans = 3;
  AppHarness h(config, control);
  auto c = client_for(h);
  const auto s = make_session(c, "town", "drive", 10);
  for (std::uint64_t seq = 0; seq < 3; ++seq)
    EXPECT_TRUE(c.put_scan("town", "drive", seq, 0.1 * static_cast<double>(seq), kitti_body(4, 0.f),
                           api::CloudFormat::kKittiBin).stored);
  httplib::Client raw("127.0.0.1", h.app().port());
  const auto refused = raw.Put("/v1/maps/town/sessions/drive/scans/3?stamp=0.3",
                               bearer(kWriteToken), kitti_body(4, 0.f), api::kKittiBinType);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 429);
  EXPECT_GE(std::stoi(refused->get_header_value("Retry-After")), 1);
  EXPECT_THAT(refused->body, HasSubstr("3 scans waiting"));
  EXPECT_EQ(h.store().get_session(s.id).scans_received, 3u);

  // The pipeline catches up a little later; the client waits as told and every scan gets in.
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    control.paused = false;  // the workers are woken by the next (refused) upload
  });
  int retries = 0;
  auto patient = client_for(h, &retries);
  for (std::uint64_t seq = 3; seq < 10; ++seq)
    EXPECT_TRUE(patient.put_scan("town", "drive", seq, 0.1 * static_cast<double>(seq), kitti_body(4, 0.f),
                                 api::CloudFormat::kKittiBin).stored);
  release.join();
  EXPECT_GE(retries, 1);
  patient.finish("town", "drive", {10});
  ASSERT_TRUE(eventually([&] { return h.store().get_session(s.id).state == storage::SessionState::kDone; }));
  const auto info = h.store().get_session(s.id);
  EXPECT_EQ(info.scans_received, 10u);
  EXPECT_EQ(info.frames, 10u);
  EXPECT_THAT(raw.Get("/metrics")->body, HasSubstr("artslam_backpressure_total{reason=\"pending_scans\"}"));
}

TEST(ServerUploads, FourSessionsUploadedAtOnceAreAllProcessed) {
  TempDir dir;
  FakeRunnerControl control;
  AppHarness h(test::test_config(dir / "store.db"), control);
  constexpr int kSessions = 4, kScans = 25;
  std::vector<std::thread> uploaders;
  for (int i = 0; i < kSessions; ++i)
    uploaders.emplace_back([&, i] {
      auto c = client_for(h);
      const std::string name = "drive" + std::to_string(i);
      make_session(c, "town", name, kScans);
      for (std::uint64_t seq = 0; seq < kScans; ++seq)
        c.put_scan("town", name, seq, 0.1 * static_cast<double>(seq), kitti_body(8, static_cast<float>(i)),
                   api::CloudFormat::kKittiBin);
      c.finish("town", name, {kScans});
    });
  for (auto& t : uploaders) t.join();
  const auto map = h.store().find_map("town");
  ASSERT_TRUE(map);
  ASSERT_TRUE(eventually([&] {
    for (const auto& s : h.store().list_sessions(map->id))
      if (s.state != storage::SessionState::kDone) return false;
    return true;
  }));
  const auto sessions = h.store().list_sessions(map->id);
  ASSERT_EQ(sessions.size(), 4u);
  for (const auto& s : sessions) {
    EXPECT_EQ(s.scans_received, static_cast<std::uint64_t>(kScans)) << s.name;
    EXPECT_EQ(s.frames, static_cast<std::uint64_t>(kScans)) << s.name;
  }
  auto c = client_for(h);
  const auto st = c.get_session("town", "drive2");
  EXPECT_EQ(st.state, "done");
  EXPECT_EQ(st.scans_processed, static_cast<std::uint64_t>(kScans));
}

TEST(ServerUploads, ARestartResumesEveryUnfinishedSession) {
  TempDir dir;
  const auto config = test::test_config(dir / "store.db");
  storage::SessionId finished_id = 0, open_id = 0;
  {
    FakeRunnerControl control;
    control.paused = true;  // nothing is processed before the "crash"
    AppHarness first(config, control);
    auto c = client_for(first);
    finished_id = make_session(c, "town", "uploaded", 6).id;
    open_id = make_session(c, "town", "half", 8).id;
    for (std::uint64_t seq = 0; seq < 6; ++seq) {
      c.put_scan("town", "uploaded", seq, 0.1 * static_cast<double>(seq), kitti_body(4, 0.f), api::CloudFormat::kKittiBin);
      if (seq < 4)
        c.put_scan("town", "half", seq, 0.1 * static_cast<double>(seq), kitti_body(4, 0.f), api::CloudFormat::kKittiBin);
    }
    c.finish("town", "uploaded", {6});
    first.stop();
    EXPECT_EQ(first.store().get_session(finished_id).frames, 0u);
  }
  FakeRunnerControl control;
  AppHarness second(config, control);
  EXPECT_EQ(second.app().resumed_sessions(), 2u);
  ASSERT_TRUE(eventually([&] { return second.store().get_session(finished_id).state == storage::SessionState::kDone; }));
  ASSERT_TRUE(eventually([&] { return second.store().get_session(open_id).frames == 4; }));
  EXPECT_EQ(second.store().get_session(finished_id).frames, 6u);
  EXPECT_EQ(second.store().get_session(open_id).state, storage::SessionState::kReceiving);
  // The half-uploaded session goes on where it was.
  auto c = client_for(second);
  const auto inv = c.scan_inventory("town", "half");
  EXPECT_EQ(inv.missing, (std::vector<SeqRange>{{4, 7}}));
}

TEST(ServerUploads, AFailingPipelineFailsItsSessionWithTheMessage) {
  TempDir dir;
  server::Logger log(server::LogLevel::kError);
  const auto config = test::test_config(dir / "store.db");
  server::ServerApp app(config, log, [](storage::MapStore&) -> server::RunnerFactory {
    return [](storage::SessionId) -> std::unique_ptr<server::SessionRunner> {
      throw std::runtime_error("the pipeline cannot start: bad calibration");
    };
  });
  std::thread t([&] { app.run(); });
  api::ClientOptions o;
  o.url = "http://127.0.0.1:" + std::to_string(app.port());
  o.token = kWriteToken;
  api::ApiClient c(o);
  const auto s = make_session(c, "town", "drive");
  c.put_scan("town", "drive", 0, 0.0, kitti_body(4, 0.f), api::CloudFormat::kKittiBin);
  ASSERT_TRUE(eventually([&] { return c.get_session("town", "drive").state == "failed"; }));
  EXPECT_THAT(c.get_session("town", "drive").error, HasSubstr("bad calibration"));
  EXPECT_EQ(app.store().get_session(s.id).state, storage::SessionState::kFailed);
  app.stop();
  t.join();
}

TEST(ServerUploads, UploadsBeyondTheInflightLimitAre503AndAStoreBusyElsewhereLosesNothing) {
  TempDir dir;
  FakeRunnerControl control;
  auto config = test::test_config(dir / "store.db");
  config.limits.max_inflight_uploads = 1;
  // No worker writes while the other process takes the lock (a worker's write made BEGIN IMMEDIATE busy).
  control.paused = true;
  AppHarness h(config, control);
  auto c = client_for(h);
  make_session(c, "town", "drive");
  c.put_scan("town", "drive", 0, 0.0, kitti_body(10, 0), api::CloudFormat::kKittiBin);

  // Another process holds the store's write lock: the next upload waits inside the store, in flight.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "store.db").c_str(), &other), SQLITE_OK);
  sqlite3_busy_timeout(other, 10000);  // waits out any write of the server's own still finishing
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  httplib::Client http("127.0.0.1", h.port());
  http.set_read_timeout(30);
  const httplib::Headers auth = bearer(kWriteToken);
  const std::string path = "/v1/maps/town/sessions/drive/scans/";
  int first_status = 0;
  std::thread first([&] {
    httplib::Client c1("127.0.0.1", h.port());
    c1.set_read_timeout(30);
    const auto r = c1.Put(path + "1?stamp=0.1", auth, kitti_body(10, 1), "application/x-kitti-bin");
    first_status = r ? r->status : -1;
  });
  const auto inflight = [&] {
    const auto m = http.Get("/metrics");
    return m && m->body.find("artslam_uploads_inflight 1\n") != std::string::npos;
  };
  const bool waiting = eventually(inflight);
  EXPECT_TRUE(waiting) << "the first upload never waited in the store";

  // The second one is refused at once, with Retry-After, and stores nothing.
  const auto refused = http.Put(path + "2?stamp=0.2", auth, kitti_body(10, 2), "application/x-kitti-bin");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_EQ(refused->get_header_value("Retry-After"), "1");
  EXPECT_THAT(refused->body, HasSubstr("storing 1 uploads already"));

  // The lock goes: the waiting upload is stored and acknowledged; the refused one, sent again, too.
  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  first.join();
  EXPECT_EQ(first_status, 201);
  const auto again = http.Put(path + "2?stamp=0.2", auth, kitti_body(10, 2), "application/x-kitti-bin");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 201);
  const auto inv = c.scan_inventory("town", "drive");
  EXPECT_EQ(inv.received, 3u);
  EXPECT_TRUE(inv.missing.empty());
  const auto metrics = http.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_THAT(metrics->body, HasSubstr("artslam_backpressure_total{reason=\"inflight_uploads\"} 1"));
  EXPECT_THAT(metrics->body, HasSubstr("artslam_uploads_inflight 0"));
}
