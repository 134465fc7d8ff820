#include "api/routes.hpp"

#include <algorithm>

#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"

namespace artslam::api {

std::vector<RouteInfo> bind_routes(httplib::Server& server, MapService& service, const RouteOptions& options,
                                   HttpMetrics& metrics) {
  const std::size_t limit = std::max(options.max_scan_bytes, options.max_json_bytes);
  server.set_payload_max_length(limit);
  // httplib answers some failures itself (no route, a body over the limit, a malformed request) with an
  // empty body; give them the API's JSON error. Bodies our handlers wrote are kept.
  server.set_error_handler([limit](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty() || res.has_header("Content-Type")) return;  // ours (a body, or a provider of one)
    if (res.status == 404)
      reply_json(res, 404, error_body("not_found", "no route for " + req.method + " " + printable(req.path)));
    else if (res.status == 413)
      reply_json(res, 413, error_body("payload_too_large", "request bodies may hold at most " + std::to_string(limit) +
                                                               " bytes"));
    else if (res.status == 400)
      reply_json(res, 400, error_body("bad_request", "malformed HTTP request"));
    else
      reply_json(res, res.status, error_body("http_" + std::to_string(res.status), "the request failed"));
  });
  Router router(server, options, metrics);
  bind_system_routes(router, service, metrics);
  bind_map_routes(router, service);
  bind_session_routes(router, service);
  bind_query_routes(router, service);
  bind_truth_routes(router, service);
  router.install_guard();
  return router.routes();
}

}  // namespace artslam::api
