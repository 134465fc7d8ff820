#pragma once
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <optional>

#include "api/http_server.hpp"
#include "api/routes.hpp"
#include "fake_service.hpp"
// After Eigen (api/routes.hpp): httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>

// The API's routes on the real HTTP server (api/http_server.hpp) on 127.0.0.1 (any free port), serving `service` in a thread.

namespace artslam::test {

inline const std::string kWriter = "w-token-0123456789";
inline const std::string kReader = "r-token-0123456789";

// The route tests' options: one read-write and one read-only token, small limits to reach them.
inline api::RouteOptions test_route_options() {
  api::RouteOptions o;
  o.tokens.read_write = {kWriter};
  o.tokens.read_only = {kReader};
  o.max_scan_bytes = 64 * 1024;
  o.max_json_bytes = 4 * 1024;
  o.max_json_points = 3;
  return o;
}

class RouteHarness {
 public:
  RouteHarness(api::MapService& service, api::RouteOptions options) : options_(std::move(options)) {
    const auto table = api::bind_routes(service, options_, metrics_);
    routes_ = table->routes();
    server_ = std::make_unique<api::HttpServer>(api::HttpServerOptions{}, table);
    port_ = server_->port();
  }
  ~RouteHarness() { server_->stop(5); }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  const std::vector<api::RouteInfo>& routes() const { return routes_; }
  // A raw client, for requests the API client would never send.
  httplib::Client raw() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(10);
    return c;
  }

 private:
  api::RouteOptions options_;
  api::HttpMetrics metrics_;
  std::unique_ptr<api::HttpServer> server_;
  std::vector<api::RouteInfo> routes_;
  int port_ = 0;
};

// The route tests' fixture: a fake service holding map "town" with session "drive1" (expecting
// `expected_scans`), its routes bound with test_route_options(), and `writes` counted from zero.
class FakeServiceRoutes : public ::testing::Test {
 protected:
  explicit FakeServiceRoutes(std::optional<std::uint64_t> expected_scans = std::nullopt) {
    service.create_map({"town", std::nullopt});
    api::CreateSessionRequest s;
    s.name = "drive1";
    s.expected_scans = expected_scans;
    service.create_session("town", s);
    service.writes = 0;
  }
  FakeService service;
  RouteHarness harness{service, test_route_options()};
  const std::string session = "/v1/maps/town/sessions/drive1";
};

}  // namespace artslam::test
