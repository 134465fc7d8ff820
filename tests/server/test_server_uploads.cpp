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
#include "storage/sqlite_map_store.hpp"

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

// Issue 14, item 10: sessions that wait for scans do not keep their pipelines forever: at most
// workers.max_held are held, the rest released (longest idle first) and, after workers.idle_release_s, all;
// a released session resumes from the store when its next scan comes.
TEST(ServerPipelines, IdleSessionsReleaseTheirPipelinesAndResumeWhenScansCome) {
  TempDir dir;
  FakeRunnerControl control;
  auto config = test::test_config(dir / "store.db");
  config.workers.max_held = 4;
  config.workers.idle_release_s = 2;
  AppHarness h(config, control);
  auto c = client_for(h);
  c.ensure_map("town");
  for (int i = 0; i < 20; ++i) {
    api::CreateSessionRequest r;
    r.name = "drive" + std::to_string(i);
    c.ensure_session("town", r);
    c.put_scan("town", r.name, 0, 0.0, kitti_body(10, 0), api::CloudFormat::kKittiBin);
  }
  const auto gauge = [&](const std::string& name) {
    httplib::Client raw("127.0.0.1", h.app().port());
    const std::string text = raw.Get("/metrics")->body;
    const auto at = text.find("\n" + name + " ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + name.size() + 2));
  };
  // Every session's scan 0 processed; no more than 4 pipelines held meanwhile.
  for (int i = 0; i < 200 && h.store().get_frame_poses(h.store().find_session(h.store().find_map("town")->id, "drive19")->id).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LE(gauge("artslam_sessions_held"), 4.0);
  EXPECT_GE(gauge("artslam_pipelines_released_total"), 16.0);
  // All of them go once idle for 2 s.
  for (int i = 0; i < 100 && gauge("artslam_sessions_held") > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(gauge("artslam_sessions_held"), 0.0);
  // A released session goes on from the store.
  const int built = control.runners_built;
  c.put_scan("town", "drive3", 1, 0.1, kitti_body(10, 1), api::CloudFormat::kKittiBin);
  const auto id = h.store().find_session(h.store().find_map("town")->id, "drive3")->id;
  for (int i = 0; i < 200 && h.store().get_frame_poses(id).size() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(h.store().get_frame_poses(id).size(), 2u);
  EXPECT_EQ(control.runners_built, built + 1);
}

// Issue 14, deletion and reprocessing through the API: a receiving session is deleted, a processing one is
// refused (409) until done, a done one with raw scans reprocessed (and without them refused), a map deleted
// with its sessions; the store's file shrinks.
TEST(ServerDeletion, SessionsAndMapsAreDeletedDoneOnesReprocessedAndTheSpaceGoesBack) {
  TempDir dir;
  FakeRunnerControl control;
  const auto config = test::test_config(dir / "store.db");
  const auto wait_state = [](api::ApiClient& c, const std::string& s, const std::string& state) {
    for (int i = 0; i < 500 && c.get_session("town", s).state != state; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return c.get_session("town", s).state;
  };
  {
    AppHarness h(config, control);
    auto c = client_for(h);
    c.ensure_map("town");
    for (const std::string name : {"kept", "open"}) {
      api::CreateSessionRequest r;
      r.name = name;
      r.keep_raw = true;
      c.ensure_session("town", r);
      for (std::uint64_t seq = 0; seq < 20; ++seq)
        c.put_scan("town", name, seq, 0.1 * static_cast<double>(seq), kitti_body(4000, static_cast<float>(seq)),
                   api::CloudFormat::kKittiBin);
    }
    c.finish("town", "kept", {});
    EXPECT_EQ(wait_state(c, "kept", "done"), "done");
  }
  const auto full = std::filesystem::file_size(dir / "store.db");
  {
    AppHarness h(config, control);
    auto c = client_for(h);
    httplib::Client raw("127.0.0.1", h.app().port());
    const httplib::Headers auth = test::bearer(test::kWriteToken);
    // A receiving session: deleted.
    EXPECT_EQ(raw.Delete("/v1/maps/town/sessions/open", auth)->status, 204);
    EXPECT_EQ(raw.Get("/v1/maps/town/sessions/open", auth)->status, 404);
    // A read-only token may not.
    EXPECT_EQ(raw.Delete("/v1/maps/town/sessions/kept", test::bearer(test::kReadToken))->status, 403);
    // A done session with its raw scans: mapped again, with an overlay.
    const auto again = raw.Post("/v1/maps/town/sessions/kept/reprocess", auth,
                                R"({"config": "graph:\n  use_gps: false\n"})", "application/json");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 202) << again->body;
    EXPECT_EQ(wait_state(c, "kept", "done"), "done");
    EXPECT_EQ(raw.Post("/v1/maps/town/sessions/kept/reprocess", auth, R"({"config": "graph:\n  no_such_key: 1\n"})",
                       "application/json")->status, 400);
    // Being mapped: refused until done.
    control.paused = true;
    api::CreateSessionRequest r;
    r.name = "busy";
    c.ensure_session("town", r);
    c.put_scan("town", "busy", 0, 0.0, kitti_body(10, 0), api::CloudFormat::kKittiBin);
    c.finish("town", "busy", {});
    const auto refused = raw.Delete("/v1/maps/town/sessions/busy", auth);
    EXPECT_EQ(refused->status, 409) << refused->body;
    EXPECT_EQ(raw.Delete("/v1/maps/town", auth)->status, 409);
    EXPECT_EQ(raw.Post("/v1/maps/town/sessions/busy/reprocess", auth, "{}", "application/json")->status, 409);
    control.paused = false;
    c.finish("town", "busy", {});  // a finish again hands the session to the workers
    EXPECT_EQ(wait_state(c, "busy", "done"), "done");
    // The whole map.
    EXPECT_EQ(raw.Delete("/v1/maps/town", auth)->status, 204);
    EXPECT_EQ(raw.Get("/v1/maps/town", auth)->status, 404);
    EXPECT_TRUE(h.store().list_maps().empty());
  }
  const auto after = std::filesystem::file_size(dir / "store.db");
  std::printf("store file: %ju bytes with two sessions of 20 scans, %ju after deleting them\n",
              static_cast<std::uintmax_t>(full), static_cast<std::uintmax_t>(after));
  EXPECT_LT(after * 4, full);
  EXPECT_EQ(storage::SqliteMapStore(dir / "store.db").integrity_check(), "ok");
}

// A session deleted while a worker steps it (a restart resumes sessions still receiving, so this happens):
// the delete waits for the turn to end instead of answering 409, and nothing of the session is left.
TEST(ServerDeletion, ASessionBeingSteppedIsDeletedOnceItsTurnEnds) {
  TempDir dir;
  FakeRunnerControl control;
  control.step_ms = 600;
  AppHarness h(test::test_config(dir / "store.db"), control);
  auto c = client_for(h);
  c.ensure_map("town");
  api::CreateSessionRequest r;
  r.name = "live";
  c.ensure_session("town", r);
  c.put_scan("town", "live", 0, 0.0, kitti_body(10, 0), api::CloudFormat::kKittiBin);
  httplib::Client raw("127.0.0.1", h.app().port());
  const auto busy = [&] { return raw.Get("/metrics")->body.find("\nartslam_workers_busy 1") != std::string::npos; };
  for (int i = 0; i < 200 && !busy(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(busy());
  const auto deleted = raw.Delete("/v1/maps/town/sessions/live", test::bearer(test::kWriteToken));
  ASSERT_TRUE(deleted);
  EXPECT_EQ(deleted->status, 204) << deleted->body;
  EXPECT_EQ(raw.Get("/v1/maps/town/sessions/live", test::bearer(test::kWriteToken))->status, 404);
  EXPECT_TRUE(h.store().list_sessions(h.store().find_map("town")->id).empty());
}
