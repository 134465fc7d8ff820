#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "api/auth.hpp"
#include "api/http_metrics.hpp"
#include "api/service.hpp"

namespace httplib {
class Server;
}

namespace artslam::api {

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

// Binds the whole API (docs/api.md, /openapi.json) to `service` on `server`: the /v1 routes (token checked
// first), /healthz, /metrics and /openapi.json, the request size limit (413), and JSON {error, detail}
// bodies for every failure httplib answers itself (unknown route, oversized or malformed request).
// `service` and `metrics` must outlive the server. Returns the routes bound, in order.
std::vector<RouteInfo> bind_routes(httplib::Server& server, MapService& service, const RouteOptions& options,
                                   HttpMetrics& metrics);

}  // namespace artslam::api
