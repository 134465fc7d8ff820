#include <algorithm>
#include <cctype>

#include "api/json_codec.hpp"
#include "api/route_table.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"

// The route table: matching, the check of a request's head before its body is read, and dispatch.

namespace artslam::api {

namespace {

bool chunked(const httplib::Request& req) {
  std::string te = req.get_header_value("Transfer-Encoding");
  for (auto& c : te) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return te.find("chunked") != std::string::npos;
}

}  // namespace

// Two Content-Lengths that differ are how requests are smuggled past a proxy.
std::optional<std::uint64_t> declared_length(const httplib::Request& req) {
  const std::size_t count = req.get_header_value_count("Content-Length");
  if (count == 0) return std::nullopt;
  if (count > 1) throw bad_request("the request has " + std::to_string(count) + " Content-Length headers; send one");
  const std::string text = req.get_header_value("Content-Length");
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
    throw bad_request("Content-Length '" + printable(text) + "' is not a byte count");
  if (req.has_header("Transfer-Encoding"))
    throw bad_request("the request has both Content-Length and Transfer-Encoding; send one");
  return std::stoull(text);
}

void RouteTable::add_page(const std::string& pattern, Handler handler) {
  routes_.push_back(Route{"GET", pattern, std::regex(pattern), Access::kOpen, 0, false, std::move(handler)});
}

std::vector<RouteInfo> RouteTable::routes() const {
  std::vector<RouteInfo> out;
  for (const auto& r : routes_)
    if (r.api) out.push_back({r.method, r.path, r.access});
  return out;
}

const Route* RouteTable::find(const std::string& method, const std::string& path, std::string* allow,
                              std::string* label) const {
  const std::string m = method == "HEAD" ? "GET" : method;
  for (const auto& r : routes_) {
    if (!std::regex_match(path, r.regex)) continue;
    if (label) *label = r.path;
    if (r.method == m) return &r;
    if (allow && allow->find(r.method) == std::string::npos) *allow += (allow->empty() ? "" : ", ") + r.method;
  }
  return nullptr;
}

bool RouteTable::refuse(const httplib::Request& req, httplib::Response& res) const {
  std::string route = "(unrouted)";
  try {
    if (!is_utf8(req.path)) throw bad_request("the request path is not UTF-8");
    for (const auto& [key, value] : req.params)
      if (!is_utf8(key) || !is_utf8(value)) throw bad_request("the query string is not UTF-8");
    const auto length = declared_length(req);
    if ((req.method == "POST" || req.method == "PUT") && !length && !chunked(req))
      throw length_required(req.method + " needs a Content-Length header (0 for an empty body)");
    std::string allow;
    const Route* match = find(req.method, req.path, &allow, &route);
    if (!match && allow.empty()) return false;  // no route: dispatch answers 404
    if (!match) {
      if (allow.find("GET") != std::string::npos) allow += ", HEAD";
      allow += ", OPTIONS";
      if (req.method == "OPTIONS") {
        res.status = 204;
      } else {
        reply_error(res, method_not_allowed(req.method + " is not a method of " + route + "; it allows " + allow));
      }
      res.set_header("Allow", allow);
      metrics_.record(route, req.method, res.status, 0.0);
      return true;
    }
    if (!match->api) return false;
    authorize(options_.tokens, req.get_header_value("Authorization"), match->access);
    if (length && *length > match->body_limit)
      throw payload_too_large(match->method + " " + match->path + " bodies may hold at most " +
                              std::to_string(match->body_limit) + " bytes; this one declares " + std::to_string(*length));
  } catch (const ApiError& e) {
    if (e.status() == 400 && options_.log) options_.log("warn", req.method + " " + printable(req.path) + ": " + e.what());
    reply_error(res, e);
    metrics_.record(route, req.method, res.status, 0.0);
    return true;
  }
  return false;
}

std::size_t RouteTable::body_limit(const httplib::Request& req) const {
  if (const Route* r = find(req.method, req.path, nullptr, nullptr); r && r->api) return r->body_limit;
  return std::max(options_.max_scan_bytes, options_.max_json_bytes);
}

void RouteTable::dispatch(httplib::Request& req, httplib::Response& res) const {
  const std::string m = req.method == "HEAD" ? "GET" : req.method;
  for (const auto& r : routes_) {
    if (r.method != m || !std::regex_match(req.path, req.matches, r.regex)) continue;
    r.handler(req, res);
    if (res.status == -1) res.status = 200;
    if (res.status == 404 && res.body.empty())
      reply_json(res, 404, error_body("not_found", "no such page: " + printable(req.path)));
    return;
  }
  reply_json(res, 404, error_body("not_found", "no route for " + req.method + " " + printable(req.path)));
}

}  // namespace artslam::api
