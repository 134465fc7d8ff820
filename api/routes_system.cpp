#include "api/bodies.hpp"
#include "api/json_codec.hpp"
#include "api/openapi.hpp"
#include "api/router.hpp"

// The open endpoints: liveness, metrics, the API's own description.

namespace artslam::api {

void bind_system_routes(Router& router, MapService& service, HttpMetrics& metrics) {
  router.add("GET", "/healthz", Access::kOpen, [&service, &options = router.options()](Exchange& ex) {
    Health h = service.health();
    if (h.version.empty()) h.version = options.version;
    h.scan_types = {kKittiBinType, kPcdType, kCompactScanType};  // what decode_scan_body reads
    reply_json(ex.res, h.status == "ok" ? 200 : 503, to_json(h));
  });
  router.add("GET", "/metrics", Access::kOpen, [&service, &metrics](Exchange& ex) {
    ex.res.status = 200;
    ex.res.set_content(service.metrics() + metrics.prometheus(), "text/plain; version=0.0.4");
  });
  router.add("GET", "/openapi.json", Access::kOpen,
             [](Exchange& ex) { ex.res.status = 200; ex.res.set_content(openapi_document(), "application/json"); });
}

}  // namespace artslam::api
