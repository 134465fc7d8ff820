#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"

// Maps and sessions: create, list, get (docs/api.md).

namespace artslam::api {

void bind_map_routes(Router& router, MapService& service) {
  const auto& limits = router.options();
  router.add("GET", "/v1/maps", Access::kRead, [&service](Exchange& ex) {
    nlohmann::json maps = nlohmann::json::array();
    const auto name = ex.query("name");
    for (const auto& m : service.list_maps())
      if (!name || m.name == *name) maps.push_back(to_json(m));
    reply_json(ex.res, 200, {{"maps", maps}});
  });
  router.add("POST", "/v1/maps", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto request = create_map_from_json(json_body(ex.req, limits.max_json_bytes));
    validate_name(request.name, "map");
    reply_json(ex.res, 201, to_json(service.create_map(request)));
  });
  router.add("GET", "/v1/maps/{map}", Access::kRead,
             [&service](Exchange& ex) { reply_json(ex.res, 200, to_json(service.get_map(ex.param("map")))); });

  router.add("GET", "/v1/maps/{map}/sessions", Access::kRead, [&service](Exchange& ex) {
    nlohmann::json sessions = nlohmann::json::array();
    const auto name = ex.query("name");
    for (const auto& s : service.list_sessions(ex.param("map")))
      if (!name || s.name == *name) sessions.push_back(to_json(s));
    reply_json(ex.res, 200, {{"sessions", sessions}});
  });
  router.add("POST", "/v1/maps/{map}/sessions", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto request = create_session_from_json(json_body(ex.req, limits.max_json_bytes));
    validate_name(request.name, "session");
    reply_json(ex.res, 201, to_json(service.create_session(ex.param("map"), request)));
  });
  router.add("GET", "/v1/maps/{map}/sessions/{session}", Access::kRead, [&service](Exchange& ex) {
    reply_json(ex.res, 200, to_json(service.get_session(ex.param("map"), ex.param("session"))));
  });
  router.add("DELETE", "/v1/maps/{map}", Access::kWrite, [&service](Exchange& ex) {
    service.delete_map(ex.param("map"));
    ex.res.status = 204;
  });
  router.add("DELETE", "/v1/maps/{map}/sessions/{session}", Access::kWrite, [&service](Exchange& ex) {
    service.delete_session(ex.param("map"), ex.param("session"));
    ex.res.status = 204;
  });
  router.add("POST", "/v1/maps/{map}/sessions/{session}/reprocess", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto request = reprocess_from_json(json_body(ex.req, limits.max_json_bytes));
    reply_json(ex.res, 202, to_json(service.reprocess(ex.param("map"), ex.param("session"), request)));
  });
}

}  // namespace artslam::api
