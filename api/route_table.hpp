#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "api/routes.hpp"

// After Eigen (through api/routes.hpp): httplib pulls in <resolv.h>, whose `_res` macro breaks Eigen.
#include <httplib.h>

// What the HTTP server serves: every route with its handler, and the check of a request's head before its
// body is read. httplib's Request and Response are the plain data of an exchange here (the client is
// httplib's too); the server that moves the bytes is api/http_server.hpp.

namespace artslam::api {

using Handler = std::function<void(const httplib::Request&, httplib::Response&)>;

struct Route {
  std::string method;  // GET, POST, PUT, DELETE
  std::string path;    // the template (/v1/maps/{map}) or, for a page, the pattern
  std::regex regex;
  Access access = Access::kOpen;
  std::size_t body_limit = 0;
  bool api = true;  // false: a page of the viewer (no token, no guard beyond well-formedness)
  Handler handler;
};

// The request's one decimal Content-Length, if it has one; ApiError bad_request for a second header, a list, a
// sign, or Transfer-Encoding beside it (RFC 9112 §6.3).
std::optional<std::uint64_t> declared_length(const httplib::Request& req);

class RouteTable {
 public:
  RouteTable(const RouteOptions& options, HttpMetrics& metrics) : options_(options), metrics_(metrics) {}

  void add(Route route) { routes_.push_back(std::move(route)); }
  // A page outside the API (the viewer's files): GET, open, matched after the API's routes.
  void add_page(const std::string& pattern, Handler handler);

  // The head check (request_guard.cpp): true if `res` now holds the answer and the body must not be read.
  // Well-formed (one decimal Content-Length, no Transfer-Encoding beside it, UTF-8 path and query, a length
  // on POST/PUT: 400, 411), a route for the path (404; 405 with Allow for another method, OPTIONS 204), the
  // token (401/403) and the declared size against the route's limit (413).
  bool refuse(const httplib::Request& req, httplib::Response& res) const;
  // The most body bytes the request's route takes (the largest limit when no route matches).
  std::size_t body_limit(const httplib::Request& req) const;
  // Runs the route's handler (req.matches set from its pattern); a JSON 404 when none matches.
  void dispatch(httplib::Request& req, httplib::Response& res) const;

  std::vector<RouteInfo> routes() const;  // the API's, in order
  const RouteOptions& options() const { return options_; }
  HttpMetrics& metrics() const { return metrics_; }

 private:
  const Route* find(const std::string& method, const std::string& path, std::string* allow, std::string* label) const;
  const RouteOptions& options_;
  HttpMetrics& metrics_;
  std::vector<Route> routes_;
};

}  // namespace artslam::api
