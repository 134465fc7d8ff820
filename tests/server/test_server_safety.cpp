#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "api/bodies.hpp"
#include "api/client.hpp"
#include "api/errors.hpp"
#include "app_harness.hpp"
#include "core/temp_dir.hpp"
#include "server/server_config.hpp"
#include "http_headers.hpp"
#include "safety_helpers.hpp"

// The Safety rules of issue 7 against the real server (store, pool, routes) on loopback: each bad request
// class gets its status and a JSON {error, detail}, and the store is unchanged by a refused request.

using namespace artslam;
using artslam::test::AppHarness;
using artslam::test::bearer;
using artslam::test::FakeRunnerControl;
using artslam::test::kReadToken;
using artslam::test::kWriteToken;
using artslam::test::TempDir;
using ::testing::HasSubstr;
using namespace artslam::test::safety;

namespace {

class ServerSafety : public artslam::test::safety::LoopbackServer {};

}  // namespace

TEST_F(ServerSafety, MissingOrUnknownTokensAre401AndChangeNothing) {
  auto c = http();
  const auto before = fingerprint(harness.store());
  const std::pair<std::string, httplib::Headers> cases[] = {
      {"no header", {}}, {"unknown token", bearer("not-a-token-at-all")}, {"basic auth", {{"Authorization", "Basic eDp5"}}}};
  for (const auto& [what, headers] : cases) {
    EXPECT_EQ(answer(c.Get("/v1/maps", headers)).status, 401) << what;
    EXPECT_EQ(answer(c.Post("/v1/maps", headers, R"({"name": "x"})", "application/json")).status, 401) << what;
    EXPECT_EQ(answer(c.Put(session + "/scans/1?stamp=0.1", headers, kitti_body(4), api::kKittiBinType)).status, 401)
        << what;
    EXPECT_EQ(answer(c.Post(session + "/finish", headers, "{}", "application/json")).status, 401) << what;
  }
  EXPECT_EQ(fingerprint(harness.store()), before);
}

TEST_F(ServerSafety, AReadOnlyTokenReadsButEveryWriteIs403AndChangesNothing) {
  auto c = http();
  const auto h = bearer(kReadToken);
  const auto before = fingerprint(harness.store());
  EXPECT_EQ(c.Get("/v1/maps", h)->status, 200);
  EXPECT_EQ(c.Get(session, h)->status, 200);
  EXPECT_EQ(answer(c.Post("/v1/maps", h, R"({"name": "x"})", "application/json")).status, 403);
  EXPECT_EQ(answer(c.Post("/v1/maps/town/sessions", h, R"({"name": "y"})", "application/json")).status, 403);
  EXPECT_EQ(answer(c.Put(session + "/scans/1?stamp=0.1", h, kitti_body(4), api::kKittiBinType)).status, 403);
  EXPECT_EQ(answer(c.Post(session + "/gps", h, R"({"fixes": [{"stamp": 1, "lat": 45, "lon": 9, "alt": 100}]})",
                          "application/json")).status,
            403);
  EXPECT_EQ(answer(c.Post(session + "/imu", h, R"({"samples": []})", "application/json")).status, 403);
  EXPECT_EQ(answer(c.Post(session + "/finish", h, "{}", "application/json")).status, 403);
  EXPECT_EQ(fingerprint(harness.store()), before);
}

TEST_F(ServerSafety, OversizedBodiesAre413AndChangeNothing) {
  auto c = http();
  const auto h = bearer(kWriteToken);
  const auto before = fingerprint(harness.store());
  const auto scan = answer(c.Put(session + "/scans/1?stamp=0.1", h, kitti_body(2049), api::kKittiBinType));
  EXPECT_EQ(scan.status, 413);
  EXPECT_EQ(scan.error, "payload_too_large");
  const std::string big_gps = R"({"fixes": [)" + std::string(5000, ' ') + "]}";
  EXPECT_EQ(answer(c.Post(session + "/gps", h, big_gps, "application/json")).status, 413);
  // Beyond the largest limit: refused by httplib before any handler, with the API's JSON error.
  EXPECT_EQ(answer(c.Put(session + "/scans/2?stamp=0.2", h, kitti_body(40000), api::kKittiBinType)).error,
            "payload_too_large");
  EXPECT_EQ(fingerprint(harness.store()), before);
  // The server is still serving.
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

TEST_F(ServerSafety, MalformedBodiesAre400NamingWhatWasWrongAndChangeNothing) {
  auto c = http();
  const auto h = bearer(kWriteToken);
  const auto before = fingerprint(harness.store());
  const std::pair<Answer, std::string> cases[] = {
      {answer(c.Put(session + "/scans/1?stamp=0.1", h, std::string(17, 'x'), api::kKittiBinType)), "multiple of 16"},
      {answer(c.Put(session + "/scans/1?stamp=0.1", h, "VERSION .7\nFIELDS x y z\nDATA ascii\n", api::kPcdType)),
       "scan 1"},
      {answer(c.Put(session + "/scans/1", h, kitti_body(2), api::kKittiBinType)), "'stamp'"},
      {answer(c.Post("/v1/maps", h, "{\"name\": [", "application/json")), "not valid JSON"},
      {answer(c.Post("/v1/maps", h, R"({"name": "no spaces please"})", "application/json")), "only letters"},
      {answer(c.Post("/v1/maps/town/sessions", h, R"({"name": "s2", "config": "tracker:\n  keyframe_delta_trans: -4\n"})",
                     "application/json")),
       "tracker.keyframe_delta_trans"},
      {answer(c.Post("/v1/maps/town/sessions", h, R"({"name": "s3", "config": "trakcer: {}\n"})", "application/json")),
       "trakcer"},
      {answer(c.Post(session + "/gps", h, R"({"fixes": [{"stamp": 1, "lat": "north"}]})", "application/json")),
       "fixes[0]"},
      {answer(c.Post(session + "/imu", h, "1.0 2.0\n", api::kOxtsType)), "30 values"},
      {answer(c.Get("/v1/maps/town/keyframes?bbox=0,0,nan,1", h)), "'bbox'"},
  };
  for (const auto& [a, needle] : cases) {
    EXPECT_EQ(a.status, 400) << needle << ": " << a.detail;
    EXPECT_EQ(a.error, "bad_request") << needle;
    EXPECT_THAT(a.detail, HasSubstr(needle));
  }
  EXPECT_EQ(answer(c.Put(session + "/scans/1?stamp=0", h, kitti_body(2), "text/plain")).status, 415);
  EXPECT_EQ(fingerprint(harness.store()), before);
}

TEST_F(ServerSafety, UnknownIdsAre404) {
  auto c = http();
  const auto h = bearer(kReadToken);
  for (const std::string path : {"/v1/maps/atlantis", "/v1/maps/777", "/v1/maps/town/sessions/nope",
                                 "/v1/maps/town/sessions/999", "/v1/maps/town/sessions/999/trajectory",
                                 "/v1/maps/atlantis/keyframes?bbox=0,0,1,1", "/v1/maps/town/export?session=zzz",
                                 "/v1/not/a/route"}) {
    const auto a = answer(c.Get(path, h));
    EXPECT_EQ(a.status, 404) << path;
    EXPECT_EQ(a.error, "not_found") << path;
  }
  // A session id of another map is not found through this map.
  api::ClientOptions o;
  o.url = harness.url();
  o.token = kWriteToken;
  api::ApiClient client(o);
  client.ensure_map("harbour");
  api::CreateSessionRequest r;
  r.name = "other";
  const auto other = client.ensure_session("harbour", r);
  EXPECT_EQ(answer(c.Get("/v1/maps/town/sessions/" + std::to_string(other.id), h)).status, 404);
}

TEST_F(ServerSafety, WrongStatesAre409) {
  auto c = http();
  const auto h = bearer(kWriteToken);
  EXPECT_EQ(answer(c.Post("/v1/maps", h, R"({"name": "town"})", "application/json")).status, 409);
  EXPECT_EQ(answer(c.Post("/v1/maps/town/sessions", h, R"({"name": "drive"})", "application/json")).status, 409);
  // Finishing with a scan missing names it.
  EXPECT_EQ(c.Put(session + "/scans/2?stamp=0.2", h, kitti_body(3), api::kKittiBinType)->status, 201);
  const auto gap = answer(c.Post(session + "/finish", h, R"({"expected_scans": 3})", "application/json"));
  EXPECT_EQ(gap.status, 409);
  EXPECT_THAT(gap.detail, HasSubstr("1 scans are missing (1)"));
  EXPECT_EQ(harness.store().find_session(harness.store().find_map("town")->id, "drive")->state,
            storage::SessionState::kReceiving);
  EXPECT_EQ(c.Put(session + "/scans/1?stamp=0.1", h, kitti_body(3), api::kKittiBinType)->status, 201);
  EXPECT_EQ(c.Post(session + "/finish", h, R"({"expected_scans": 3})", "application/json")->status, 202);
  // No new scans once finished, but a re-sent one is still answered as stored.
  EXPECT_EQ(answer(c.Put(session + "/scans/3?stamp=0.3", h, kitti_body(3), api::kKittiBinType)).status, 409);
  EXPECT_EQ(c.Put(session + "/scans/2?stamp=0.2", h, kitti_body(3), api::kKittiBinType)->status, 200);
  EXPECT_EQ(answer(c.Post(session + "/gps", h, R"({"fixes": []})", "application/json")).status, 409);
  EXPECT_EQ(c.Post(session + "/finish", h, "{}", "application/json")->status, 202);  // finishing twice is fine
}

TEST_F(ServerSafety, OpenEndpointsAnswerWithoutToken) {
  auto c = http();
  const auto health = c.Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(nlohmann::json::parse(health->body)["store"], "ok");
  const auto metrics = c.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_THAT(metrics->body, HasSubstr("artslam_scans_received_total 1"));
  EXPECT_THAT(metrics->body, HasSubstr("artslam_sessions{state=\"receiving\"} 1"));
  const auto doc = nlohmann::json::parse(c.Get("/openapi.json")->body);
  EXPECT_TRUE(doc["paths"].contains("/v1/maps/{map}/sessions/{session}/scans/{seq}"));
}

TEST(ServerStartup, RefusesToListenBeyondLoopbackWithoutAToken) {
  TempDir dir;
  auto config = test::test_config(dir / "store.db");
  config.tokens = {};
  config.http.host = "0.0.0.0";
  server::Logger log(server::LogLevel::kError);
  try {
    server::ServerApp app(config, log);
    FAIL() << "listened on 0.0.0.0 without a token";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("without a token"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "store.db"));  // refused before anything was opened
  // A token file works as well as a token, and short tokens are refused.
  test::write_text(dir / "tokens.txt", "# tokens\n\nshort\n");
  config.tokens.read_write_file = (dir / "tokens.txt").string();
  EXPECT_THROW(server::resolve_tokens(config), std::runtime_error);
  test::write_text(dir / "tokens.txt", "# tokens\nlong-enough-token\n");
  EXPECT_EQ(server::resolve_tokens(config).read_write, std::vector<std::string>{"long-enough-token"});
}

TEST(ServerConfigFile, TheShippedFileDocumentsEveryKeyWithItsDefault) {
  std::ifstream in(std::string(ARTSLAM_SOURCE_DIR) + "/configs/server.yaml");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  const auto shipped = server::parse_server_config(text.str(), "configs/server.yaml");
  const server::ServerConfig defaults;
  EXPECT_EQ(shipped.http.host, defaults.http.host);
  EXPECT_EQ(shipped.http.port, defaults.http.port);
  EXPECT_EQ(shipped.store.path, defaults.store.path);
  EXPECT_EQ(shipped.workers.threads, defaults.workers.threads);
  EXPECT_EQ(shipped.limits.max_scan_bytes, defaults.limits.max_scan_bytes);
  EXPECT_EQ(shipped.limits.max_pending_scans, defaults.limits.max_pending_scans);
  EXPECT_EQ(shipped.tokens.read_write, defaults.tokens.read_write);
  // Every key appears, with a comment on its line.
  std::map<std::string, std::string> lines;
  std::string section, line;
  std::istringstream lines_in(text.str());
  while (std::getline(lines_in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    if (line[0] != ' ') section = line.substr(0, colon);
    else lines[section + "." + line.substr(line.find_first_not_of(' '), colon - line.find_first_not_of(' '))] = line;
  }
  for (const auto& key : server::server_config_keys()) {
    ASSERT_TRUE(lines.count(key)) << key << " is not in configs/server.yaml";
    EXPECT_THAT(lines[key], HasSubstr("#")) << key << " has no comment";
  }
}

TEST(ServerConfigFile, ErrorsNameTheFileTheKeyAndTheReason) {
  const auto error = [](const std::string& text) {
    try {
      server::parse_server_config(text, "my.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("http:\n  prot: 80\n"), HasSubstr("my.yaml: http.prot: unknown key"));
  EXPECT_THAT(error("htp:\n  port: 80\n"), HasSubstr("my.yaml: htp: unknown section"));
  EXPECT_THAT(error("http:\n  port: 99999\n"), HasSubstr("http.port"));
  EXPECT_THAT(error("http:\n  port: eighty\n"), HasSubstr("http.port: 'eighty' has the wrong type"));
  EXPECT_THAT(error("limits:\n  max_scan_bytes: -5\n"), HasSubstr("limits.max_scan_bytes"));
  EXPECT_THAT(error("tokens:\n  read_write: secret\n"), HasSubstr("tokens.read_write: must be a list"));
  EXPECT_THAT(error("log:\n  level: loud\n"), HasSubstr("log.level"));
  EXPECT_EQ(server::parse_server_config("workers:\n  threads: 4\n", "x").workers.threads, 4);
}
