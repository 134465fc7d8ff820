#pragma once
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "api/client.hpp"
#include "app_harness.hpp"
#include "core/temp_dir.hpp"
#include "storage/map_store.hpp"
#include "http_headers.hpp"

// What the safety tests of the real server share: a scan body, an answer's {error, detail}, a store's counts.

namespace artslam::test::safety {

inline std::string kitti_body(std::size_t points) {
  std::string body(16 * points, '\0');
  for (std::size_t i = 0; i < points; ++i) {
    const float rec[4] = {static_cast<float>(i), 1.f, 2.f, 0.5f};
    std::memcpy(body.data() + 16 * i, rec, 16);
  }
  return body;
}

struct Answer {
  int status = 0;
  std::string error, detail;
};
inline Answer answer(const httplib::Result& r) {
  if (!r) return {-1, "no answer", ""};
  const auto j = nlohmann::json::parse(r->body, nullptr, false);
  if (!j.is_object() || !j.contains("error")) return {r->status, "(not JSON)", r->body};
  return {r->status, j["error"].get<std::string>(), j["detail"].get<std::string>()};
}

// A store's counts, to show nothing changed.
inline std::string fingerprint(storage::MapStore& store) {
  std::ostringstream out;
  for (const auto& m : store.list_maps()) {
    out << m.name << ":" << m.sessions << ";";
    for (const auto& s : store.list_sessions(m.id))
      out << s.name << "/" << storage::to_string(s.state) << "/" << s.scans_received << "/" << s.gps_fixes << "/"
          << s.imu_samples << ";";
  }
  return out.str();
}

// The real server on loopback with small body limits, a map 'town' and a session 'drive' holding scan 0.
class LoopbackServer : public ::testing::Test {
 protected:
  LoopbackServer() : config(make_config()), harness(config, control) {}
  server::ServerConfig make_config() {
    auto c = test::test_config(dir / "store.db");
    c.limits.max_scan_bytes = 32 * 1024;
    c.limits.max_json_bytes = 4 * 1024;
    return c;
  }
  void SetUp() override {
    api::ClientOptions o;
    o.url = harness.url();
    o.token = kWriteToken;
    api::ApiClient client(o);
    client.ensure_map("town");
    api::CreateSessionRequest r;
    r.name = "drive";
    client.ensure_session("town", r);
    client.put_scan("town", "drive", 0, 0.0, kitti_body(10), api::CloudFormat::kKittiBin);
  }
  httplib::Client http() const {
    httplib::Client c("127.0.0.1", harness.port());
    c.set_read_timeout(10);
    return c;
  }
  TempDir dir;
  FakeRunnerControl control;
  server::ServerConfig config;
  AppHarness harness;
  const std::string session = "/v1/maps/town/sessions/drive";
};

}  // namespace artslam::test::safety
