#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "api/auth.hpp"
#include "api/http_metrics.hpp"
#include "api/service.hpp"


namespace artslam::api {

class RouteTable;

struct RouteOptions {
  Tokens tokens;
  std::size_t max_scan_bytes = 64u << 20;  // a scan body (a KITTI scan is ~2 MB); larger: 413
  std::size_t max_json_bytes = 8u << 20;   // a JSON or OXTS body; larger: 413
  std::size_t max_json_points = 2'000'000;  // points a JSON region answer may hold; more: 413 (ask for PCD)
  std::string version;                     // reported by /healthz
  // Where the routes log (level: "warn", "error"); unexpected failures are logged with their request.
  std::function<void(const std::string& level, const std::string& message)> log;
};

struct RouteInfo {
  std::string method, path;  // path template, OpenAPI style: /v1/maps/{map}
  Access access = Access::kRead;
};

// The whole API (docs/api.md, /openapi.json) on `service`: the /v1 routes (token checked first), /healthz,
// /metrics and /openapi.json, with the request limits and JSON {error, detail} bodies for every failure.
// `service`, `options` and `metrics` must outlive the table. Serve it with api::HttpServer.
std::shared_ptr<RouteTable> bind_routes(MapService& service, const RouteOptions& options, HttpMetrics& metrics);

}  // namespace artslam::api
