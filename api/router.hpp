#pragma once
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "api/errors.hpp"
#include "api/route_table.hpp"
#include "api/routes.hpp"

// After Eigen (through api/routes.hpp): httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen.
#include <httplib.h>

// Internal to api/: binding handlers with path templates, the token check, error mapping and metrics.

namespace artslam::api {

struct Exchange {
  const httplib::Request& req;
  httplib::Response& res;
  std::map<std::string, std::string> path;  // the template's {names} -> their values

  std::optional<std::string> query(const char* key) const;
  const std::string& param(const char* name) const { return path.at(name); }
};

void reply_json(httplib::Response& res, int status, const nlohmann::json& body);
void reply_error(httplib::Response& res, const ApiError& error);
// The request body as JSON: payload_too_large above `limit`, bad_request naming the parse error.
// An empty body is null.
nlohmann::json json_body(const httplib::Request& req, std::size_t limit);

// Adds the API's routes to a table: each handler gets its path parameters, the token check, the error mapping
// and its metrics. Handlers keep references to the options and metrics, which must outlive the table.
class Router {
 public:
  explicit Router(RouteTable& table) : table_(table) {}
  // `path` is a template such as /v1/maps/{map}/sessions/{session}/scans/{seq}; {seq} matches digits,
  // other names any non-empty segment.
  // `body_limit`: the most bytes its body may hold (0: options.max_json_bytes).
  void add(const std::string& method, const std::string& path, Access access, std::function<void(Exchange&)> handler,
           std::size_t body_limit = 0);
  const RouteOptions& options() const { return table_.options(); }

 private:
  RouteTable& table_;
};

void bind_system_routes(Router& router, MapService& service, HttpMetrics& metrics);
void bind_map_routes(Router& router, MapService& service);
void bind_session_routes(Router& router, MapService& service);
void bind_query_routes(Router& router, MapService& service);
void bind_truth_routes(Router& router, MapService& service);

}  // namespace artslam::api
