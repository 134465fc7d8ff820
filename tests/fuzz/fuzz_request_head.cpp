// The part of the HTTP request path the project owns (libmicrohttpd parses the bytes): the route table's check
// of a request's head (RouteTable::refuse) and dispatch, on requests made of the input: a first line
// "METHOD PATH", then "Key: Value" headers and "?key=value" parameters.
#include <sstream>

#include "api/route_table.hpp"
#include "api/router.hpp"
#include "tests/fuzz/fuzz_util.hpp"

namespace {

const artslam::api::RouteTable& table() {
  using namespace artslam::api;
  static RouteOptions options = [] {
    RouteOptions o;
    o.tokens.read_write = {"write-token-0123"};
    o.tokens.read_only = {"read-token-0123"};
    o.max_scan_bytes = 1 << 16;
    o.max_json_bytes = 1 << 12;
    return o;
  }();
  static HttpMetrics metrics;
  static RouteTable t = [] {
    RouteTable routes(options, metrics);
    Router r(routes);
    const auto ok = [](Exchange& ex) { reply_json(ex.res, 200, {{"path", ex.path}}); };
    r.add("GET", "/healthz", Access::kOpen, ok);
    r.add("GET", "/v1/maps/{map}", Access::kRead, ok);
    r.add("DELETE", "/v1/maps/{map}", Access::kWrite, ok);
    r.add("PUT", "/v1/maps/{map}/sessions/{session}/scans/{seq}", Access::kWrite, ok, options.max_scan_bytes);
    r.add("POST", "/v1/maps/{map}/sessions/{session}/gps", Access::kWrite, ok);
    routes.add_page("/", [](const httplib::Request&, httplib::Response& res) { res.status = 200; });
    return routes;
  }();
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in{std::string(artslam::fuzz::text(data, size))};
  httplib::Request req;
  std::string line;
  if (!std::getline(in, line)) return 0;
  const auto space = line.find(' ');
  req.method = line.substr(0, space);
  req.path = space == std::string::npos ? "/" : line.substr(space + 1);
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '?') {
      const auto eq = line.find('=');
      req.params.emplace(line.substr(1, eq == std::string::npos ? std::string::npos : eq - 1),
                         eq == std::string::npos ? "" : line.substr(eq + 1));
    } else if (const auto colon = line.find(':'); colon != std::string::npos) {
      req.headers.emplace(line.substr(0, colon), line.substr(std::min(line.size(), colon + 2)));
    }
  }
  httplib::Response res;
  if (!table().refuse(req, res)) table().dispatch(req, res);
  if (res.status < 100 || res.status > 599) __builtin_trap();  // every request gets an answer
  return 0;
}
