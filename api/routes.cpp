#include "api/routes.hpp"

#include "api/router.hpp"

namespace artslam::api {

std::shared_ptr<RouteTable> bind_routes(MapService& service, const RouteOptions& options, HttpMetrics& metrics) {
  auto table = std::make_shared<RouteTable>(options, metrics);
  Router router(*table);
  bind_system_routes(router, service, metrics);
  bind_map_routes(router, service);
  bind_session_routes(router, service);
  bind_query_routes(router, service);
  bind_truth_routes(router, service);
  return table;
}

}  // namespace artslam::api
