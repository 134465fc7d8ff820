#pragma once
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "api/errors.hpp"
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

// Binds routes; lives only while they are bound (handlers keep references to the options and metrics,
// which must outlive the server).
class Router {
 public:
  Router(httplib::Server& server, const RouteOptions& options, HttpMetrics& metrics)
      : server_(server), options_(options), metrics_(metrics) {}
  // `path` is a template such as /v1/maps/{map}/sessions/{session}/scans/{seq}; {seq} matches digits,
  // other names any non-empty segment.
  // `body_limit`: the most bytes its body may hold (0: options.max_json_bytes).
  void add(const std::string& method, const std::string& path, Access access, std::function<void(Exchange&)> handler,
           std::size_t body_limit = 0);
  const std::vector<RouteInfo>& routes() const { return routes_; }
  const RouteOptions& options() const { return options_; }

  // Once every route is added: a check of each request's head before its body is read (request_guard.cpp):
  // well-formed (one numeric Content-Length, UTF-8 path and query, a length on a POST/PUT: 400, 411), a route
  // for its path (else 404, or 405 with Allow for another method), and for a body over 1 MiB the token
  // (401/403) and its declared size (413), answered at once without reading it.
  void install_guard();

  struct Bound {
    std::string method, path;
    std::regex regex;
    Access access;
    std::size_t body_limit;
  };

 private:
  httplib::Server& server_;
  const RouteOptions& options_;
  HttpMetrics& metrics_;
  std::vector<RouteInfo> routes_;
  std::vector<Bound> bound_;
};

void bind_system_routes(Router& router, MapService& service, HttpMetrics& metrics);
void bind_map_routes(Router& router, MapService& service);
void bind_session_routes(Router& router, MapService& service);
void bind_query_routes(Router& router, MapService& service);
void bind_truth_routes(Router& router, MapService& service);

}  // namespace artslam::api
