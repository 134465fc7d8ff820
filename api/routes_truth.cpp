#include <algorithm>

#include "api/bodies.hpp"
#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "core/eval/report.hpp"

// A session's ground truth and its accuracy report against it, and the loop closures a viewer draws
// (docs/api.md).

namespace artslam::api {

namespace {

Trajectory truth_body(const Exchange& ex, std::size_t limit) {
  if (ex.req.body.size() > limit)
    throw payload_too_large("ground truth bodies may hold at most " + std::to_string(limit) + " bytes, this one has " +
                            std::to_string(ex.req.body.size()));
  const std::string type = ex.req.get_header_value("Content-Type");
  if (!media_type_is(type, kKittiPosesType) && !media_type_is(type, "text/plain"))
    throw unsupported_media_type("ground truth is sent as " + std::string(kKittiPosesType) +
                                 " (or text/plain): KITTI pose lines; got '" + type + "'");
  if (ex.req.body.empty()) throw bad_request("the ground truth body is empty (one KITTI pose line per scan)");
  return ground_truth_from_kitti_text(ex.req.body);
}

void reply_loops(Exchange& ex, const std::vector<LoopView>& loops) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& l : loops) list.push_back(to_json(l));
  reply_json(ex.res, 200, {{"loops", list}, {"count", list.size()}});
}

}  // namespace

void bind_truth_routes(Router& router, MapService& service) {
  const auto& limits = router.options();
  const std::string map = "/v1/maps/{map}";
  const std::string session = map + "/sessions/{session}";

  router.add("GET", map + "/loops", Access::kRead,
             [&service](Exchange& ex) { reply_loops(ex, service.loops(ex.param("map"), ex.query("session"))); });
  router.add("GET", session + "/loops", Access::kRead, [&service](Exchange& ex) {
    reply_loops(ex, service.loops(ex.param("map"), ex.param("session")));
  });
  router.add("PUT", session + "/groundtruth", Access::kWrite, [&service, &limits](Exchange& ex) {
    const Trajectory truth = truth_body(ex, limits.max_json_bytes);
    const std::size_t stored = service.put_ground_truth(ex.param("map"), ex.param("session"), truth);
    reply_json(ex.res, 200, {{"poses", stored}});
  });
  router.add("GET", session + "/report", Access::kRead, [&service](Exchange& ex) {
    reply_json(ex.res, 200, to_json(service.report(ex.param("map"), ex.param("session"))));
  });
  router.add("GET", session + "/report/{plot}", Access::kRead, [&service](Exchange& ex) {
    // Only names of the fixed list reach the service; nothing of the request becomes a path.
    const std::string& plot = ex.param("plot");
    const auto& names = eval_plot_names();
    if (std::find(names.begin(), names.end(), plot) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw not_found("no report plot named '" + plot + "' (plots: " + list + ")");
    }
    const Download d = service.report_plot(ex.param("map"), ex.param("session"), plot);
    ex.res.status = 200;
    ex.res.set_content(d.body, d.content_type);
  });
}

}  // namespace artslam::api
