#include "api/bodies.hpp"
#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"

// Reading maps: trajectories, region queries (keyframes, points), exports (docs/api.md).

namespace artslam::api {

namespace {

void reply_download(httplib::Response& res, const Download& d) {
  res.status = 200;
  for (const auto& [k, v] : d.headers) res.set_header(k, v);
  if (!d.filename.empty()) res.set_header("Content-Disposition", "attachment; filename=\"" + d.filename + "\"");
  res.set_content(d.body, d.content_type);
}

// ?bbox=… (ENU metres) or ?bbox_wgs84=… (degrees): exactly one when `required`, at most one otherwise.
void read_box(const Exchange& ex, std::optional<EnuBox>& enu, std::optional<Wgs84Box>& wgs84, bool required) {
  const auto b = ex.query("bbox");
  const auto w = ex.query("bbox_wgs84");
  if (b && w) throw bad_request("give either 'bbox' (ENU metres) or 'bbox_wgs84' (degrees), not both");
  if (required && !b && !w) throw bad_request("a region needs 'bbox' (xmin,ymin,xmax,ymax) or 'bbox_wgs84' (west,south,east,north)");
  if (b) enu = parse_enu_box(*b, "bbox");
  if (w) wgs84 = parse_wgs84_box(*w, "bbox_wgs84");
}

RegionQuery region_query(const Exchange& ex) {
  RegionQuery q;
  read_box(ex, q.enu, q.wgs84, true);
  q.session = ex.query("session");
  if (const auto v = ex.query("voxel")) {
    q.voxel = parse_voxel(*v);
  }
  return q;
}

ExportRequest export_request(const Exchange& ex, const std::optional<std::string>& session) {
  ExportRequest r;
  r.format = ex.query("format").value_or("pcd");
  r.crs = ex.query("crs").value_or("enu");
  if (r.format != "pcd" && r.format != "ply" && r.format != "bt")
    throw bad_request("parameter 'format': '" + r.format + "' is not pcd, ply or bt");
  if (r.crs != "enu" && r.crs != "utm" && r.crs != "ecef")
    throw bad_request("parameter 'crs': '" + r.crs + "' is not enu, utm or ecef");
  if (r.format == "bt" && r.crs != "enu")
    throw bad_request("an OctoMap (.bt) is in the map frame (ENU); 'crs' must be enu");
  r.session = session ? session : ex.query("session");
  read_box(ex, r.enu, r.wgs84, false);
  if (const auto v = ex.query("voxel")) {
    r.voxel = parse_voxel(*v);
  }
  return r;
}

TrajectoryFormat trajectory_format(const Exchange& ex) {
  return parse_trajectory_format(ex.query("format").value_or("kitti"));
}

}  // namespace

void bind_query_routes(Router& router, MapService& service) {
  const auto& limits = router.options();
  const std::string map = "/v1/maps/{map}";
  const std::string session = map + "/sessions/{session}";

  router.add("GET", session + "/trajectory", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.trajectory(ex.param("map"), ex.param("session"), trajectory_format(ex)));
  });
  router.add("GET", map + "/trajectory", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.trajectory(ex.param("map"), ex.query("session"), trajectory_format(ex)));
  });
  router.add("GET", map + "/keyframes", Access::kRead, [&service](Exchange& ex) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& k : service.region_keyframes(ex.param("map"), region_query(ex))) list.push_back(to_json(k));
    reply_json(ex.res, 200, {{"keyframes", list}, {"count", list.size()}});
  });
  router.add("GET", map + "/points", Access::kRead, [&service, &limits](Exchange& ex) {
    const std::string format = ex.query("format").value_or("pcd");
    if (format != "pcd" && format != "json") throw bad_request("parameter 'format': '" + format + "' is not pcd or json");
    const RegionPoints points = service.region_points(ex.param("map"), region_query(ex));
    ex.res.set_header("X-Artslam-Keyframes", std::to_string(points.keyframes));
    if (format == "pcd") {
      ex.res.status = 200;
      ex.res.set_content(encode_pcd_binary(points.cloud), kPcdType);
      return;
    }
    if (points.cloud.size() > limits.max_json_points)
      throw payload_too_large(std::to_string(points.cloud.size()) + " points are more than a JSON answer may hold (" +
                              std::to_string(limits.max_json_points) + "); ask for format=pcd, a larger voxel or a smaller box");
    reply_json(ex.res, 200, to_json(points));
  });
  router.add("GET", session + "/export", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.export_map(ex.param("map"), export_request(ex, ex.param("session"))));
  });
  router.add("GET", map + "/export", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.export_map(ex.param("map"), export_request(ex, std::nullopt)));
  });
}

}  // namespace artslam::api
