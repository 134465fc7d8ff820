#include "api/openapi.hpp"

#include <nlohmann/json.hpp>

namespace artslam::api {

namespace {

using nlohmann::json;

json ref(const std::string& schema) { return {{"$ref", "#/components/schemas/" + schema}}; }
json json_content(const json& schema) { return {{"application/json", {{"schema", schema}}}}; }
json reply(const std::string& description, const json& schema) {
  return {{"description", description}, {"content", json_content(schema)}};
}
json file_reply(const std::string& description, const std::vector<std::string>& types) {
  json content = json::object();
  for (const auto& t : types) content[t] = {{"schema", {{"type", "string"}, {"format", "binary"}}}};
  return {{"description", description}, {"content", content}};
}
json path_param(const std::string& name, const std::string& description) {
  return {{"name", name}, {"in", "path"}, {"required", true}, {"description", description}, {"schema", {{"type", "string"}}}};
}
json query_param(const std::string& name, const std::string& description, const json& schema = {{"type", "string"}},
                 bool required = false) {
  return {{"name", name}, {"in", "query"}, {"required", required}, {"description", description}, {"schema", schema}};
}
json enum_of(std::initializer_list<const char*> values, const char* def) {
  return {{"type", "string"}, {"enum", json(values)}, {"default", def}};
}

// The error answers every /v1 operation may give, by the rules of the Safety section.
json with_errors(json responses, bool write) {
  const json error = reply("error", ref("Error"));
  responses["400"] = error;
  responses["401"] = error;
  if (write) responses["403"] = error;
  responses["404"] = error;
  responses["413"] = error;
  responses["429"] = error;
  responses["503"] = error;
  return responses;
}

json op(const std::string& summary, json parameters, json responses, bool write, bool secured = true,
        json body = nullptr) {
  json o = {{"summary", summary}, {"responses", secured ? with_errors(std::move(responses), write) : responses}};
  if (!parameters.empty()) o["parameters"] = std::move(parameters);
  if (!body.is_null()) o["requestBody"] = std::move(body);
  if (!secured) o["security"] = json::array();
  return o;
}

json schemas() {
  const json number = {{"type", "number"}}, integer = {{"type", "integer"}}, string = {{"type", "string"}};
  const json geo = {{"type", "object"},
                    {"properties", {{"latitude", number}, {"longitude", number}, {"altitude", number}}},
                    {"required", {"latitude", "longitude"}}};
  const json xyz = {{"type", "array"}, {"items", number}, {"minItems", 3}, {"maxItems", 3}};
  const json xy_list = {{"type", "array"}, {"items", {{"type", "array"}, {"items", number}, {"minItems", 2}, {"maxItems", 2}}}};
  const json numbers = {{"type", "array"}, {"items", number}};
  const json pose = {{"type", "array"}, {"items", number}, {"minItems", 16}, {"maxItems", 16},
                     {"description", "row-major 4x4 matrix"}};
  return {
      {"Error", {{"type", "object"}, {"properties", {{"error", string}, {"detail", string}}}, {"required", {"error", "detail"}}}},
      {"GeoPoint", geo},
      {"Box", {{"type", "object"},
               {"properties", {{"min", xyz}, {"max", xyz}}},
               {"description", "map frame (ENU at the map origin), metres"}}},
      {"Map", {{"type", "object"},
               {"properties", {{"id", integer}, {"name", string}, {"origin", ref("GeoPoint")}, {"created_at", number},
                               {"sessions", integer}, {"keyframes", integer},
                               {"bounds", {{"allOf", {ref("Box")}}, {"nullable", true},
                                           {"description", "every keyframe's map-frame bounds; null without keyframes"}}}}}}},
      {"NewMap", {{"type", "object"}, {"properties", {{"name", string}, {"origin", ref("GeoPoint")}}}, {"required", {"name"}}}},
      {"Session", {{"type", "object"},
                   {"properties", {{"id", integer}, {"map_id", integer}, {"map", string}, {"name", string},
                                   {"state", {{"type", "string"}, {"enum", {"receiving", "processing", "done", "failed"}}}},
                                   {"expected_scans", integer}, {"scans_received", integer}, {"scans_processed", integer},
                                   {"keyframes", integer}, {"loops", integer}, {"gps_fixes", integer},
                                   {"imu_samples", integer}, {"ground_truth", integer}, {"scans_per_s", number},
                                   {"trajectory_version", integer},
                                   {"error", string},
                                   {"created_at", number}, {"updated_at", number}}}}},
      {"NewSession", {{"type", "object"},
                      {"properties", {{"name", string},
                                      {"config", {{"type", "array"}, {"items", string},
                                                  {"description", "SLAM config overlays, YAML text, applied in order"}}},
                                      {"dataset", {{"type", "object"}}}, {"keep_raw", {{"type", "boolean"}}},
                                      {"expected_scans", integer}}},
                      {"required", {"name"}}}},
      {"ScanInventory", {{"type", "object"},
                         {"properties", {{"received", integer}, {"expected", integer}, {"missing_count", integer},
                                         {"missing", {{"type", "array"},
                                                      {"items", {{"type", "array"}, {"items", integer}, {"minItems", 2}, {"maxItems", 2}}},
                                                      {"description", "[first, last] seq ranges, a page of them"}}},
                                         {"more", {{"type", "boolean"}}}}}}},
      {"PutScanResult", {{"type", "object"}, {"properties", {{"seq", integer}, {"stored", {{"type", "boolean"}}}}}}},
      {"GpsFix", {{"type", "object"},
                  {"properties", {{"stamp", number}, {"lat", number}, {"lon", number}, {"alt", number},
                                  {"covariance_enu", {{"type", "array"}, {"items", number}, {"minItems", 9}, {"maxItems", 9}}},
                                  {"status", {{"type", "string"}, {"enum", {"invalid", "no_fix", "single", "differential", "rtk_float", "rtk_fixed"}}}},
                                  {"satellites", integer}}},
                  {"required", {"stamp", "lat", "lon", "alt"}}}},
      {"ImuSample", {{"type", "object"},
                     {"properties", {{"stamp", number},
                                     {"acc", {{"type", "array"}, {"items", number}, {"minItems", 3}, {"maxItems", 3}}},
                                     {"gyro", {{"type", "array"}, {"items", number}, {"minItems", 3}, {"maxItems", 3}}},
                                     {"orientation", {{"type", "array"}, {"items", number}, {"minItems", 4}, {"maxItems", 4},
                                                      {"description", "unit quaternion w, x, y, z: IMU frame to ENU"}}}}},
                     {"required", {"stamp", "acc", "gyro"}}}},
      {"GpsBatch", {{"type", "object"}, {"properties", {{"fixes", {{"type", "array"}, {"items", ref("GpsFix")}}}}}}},
      {"ImuBatch", {{"type", "object"}, {"properties", {{"samples", {{"type", "array"}, {"items", ref("ImuSample")}}}}}}},
      {"BatchResult", {{"type", "object"}, {"properties", {{"received", integer}, {"new", integer}}}}},
      {"Finish", {{"type", "object"}, {"properties", {{"expected_scans", integer}}}}},
      {"Reprocess", {{"type", "object"},
                     {"properties", {{"config", {{"description", "SLAM config overlays: a YAML text or a list of them"}}}}}}},
      {"Keyframe", {{"type", "object"},
                    {"properties", {{"session_id", integer}, {"id", integer}, {"scan_seq", integer}, {"stamp", number},
                                    {"pose", pose}, {"points", integer}, {"bounds", {{"type", "object"}}}}}}},
      {"Points", {{"type", "object"},
                  {"properties", {{"points", {{"type", "array"}, {"items", {{"type", "array"}, {"items", number}}}}},
                                  {"count", integer}, {"keyframes", integer}, {"points_read", integer}}}}},
      {"Loop", {{"type", "object"},
                {"properties", {{"session_id", integer}, {"from", integer}, {"to", integer}, {"from_scan", integer},
                                {"to_scan", integer}, {"from_position", xyz}, {"to_position", xyz},
                                {"fitness", {{"type", "number"}, {"nullable", true}}}}}}},
      {"MapOptimization", {{"type", "object"},
                           {"properties", {{"id", integer}, {"session_id", integer}, {"session", string},
                                           {"state", {{"type", "string"}, {"enum", {"pending", "done", "failed", "skipped"}}}},
                                           {"sessions", integer}, {"free_keyframes", integer}, {"fixed_keyframes", integer},
                                           {"edges", integer}, {"iterations", integer}, {"links", integer}, {"ms", number},
                                           {"max_shift_m", number}, {"requested_at", number},
                                           {"finished_at", {{"type", "number"}, {"nullable", true}}}, {"error", string}}}}},
      {"MapOptimizations", {{"type", "object"},
                            {"properties", {{"optimizations", {{"type", "array"}, {"items", ref("MapOptimization")}}},
                                            {"count", integer}}}}},
      {"Loops", {{"type", "object"},
                 {"properties", {{"loops", {{"type", "array"}, {"items", ref("Loop")}}}, {"count", integer}}}}},
      {"TruthStored", {{"type", "object"}, {"properties", {{"poses", integer}}}}},
      {"Report", {{"type", "object"},
                  {"properties", {{"session_id", integer}, {"state", string}, {"frames_compared", integer},
                                  {"evaluation", {{"type", "object"}, {"description", "as artslam run's report.json eval"}}},
                                  {"plots", {{"type", "array"}, {"items", string}}},
                                  {"series", {{"type", "object"}, {"properties", {{"distance_m", numbers}, {"ate_m", numbers}}}}},
                                  {"xy", {{"type", "object"}, {"properties", {{"estimate", xy_list}, {"truth", xy_list}}}}}}}}},
      {"Health", {{"type", "object"},
                  {"properties", {{"status", string}, {"version", string}, {"uptime_s", number}, {"store", string},
                                  {"scan_types", {{"type", "array"}, {"items", string},
                                                  {"description", "scan body media types the server decodes"}}}}}}},
  };
}

json build() {
  const json map = path_param("map", "map id or name");
  const json session = path_param("session", "session id or name");
  const json seq = path_param("seq", "the scan's index in its drive, from 0");
  const json bbox = query_param("bbox", "ENU box in the map frame, metres: xmin,ymin,xmax,ymax[ or xmin,ymin,zmin,xmax,ymax,zmax]");
  const json bbox_wgs84 = query_param("bbox_wgs84", "WGS84 box, degrees: west,south,east,north");
  const json session_q = query_param("session", "one session only (id or name)");
  const json traj_format = query_param("format", "trajectory format", enum_of({"kitti", "tum", "geojson"}, "kitti"));
  const json traj_version = query_param("version", "an earlier version of the session's trajectory (0: as mapped; default: the latest)",
                                        {{"type", "integer"}, {"minimum", 0}});
  const json export_params = {query_param("format", "file format", enum_of({"pcd", "ply", "las", "bt"}, "pcd")),
                              query_param("crs", "coordinates (bt: enu only)", enum_of({"enu", "utm", "ecef"}, "enu")),
                              bbox, bbox_wgs84,
                              query_param("voxel", "merging voxel, metres (0: every point; default: the server's map voxel)",
                                          {{"type", "number"}})};
  const json trajectory_files = file_reply("every scan's pose", {"text/plain", "application/geo+json"});
  const json export_files = file_reply("the map file", {"application/x-pcd", "application/x-ply", "application/vnd.las", "application/octet-stream"});

  json paths;
  paths["/healthz"]["get"] = op("Liveness and the store's state", json::array(),
                                {{"200", reply("serving", ref("Health"))}, {"503", reply("stopping", ref("Health"))}},
                                false, false);
  paths["/metrics"]["get"] = op("Prometheus metrics", json::array(),
                                {{"200", file_reply("text exposition format 0.0.4", {"text/plain"})}}, false, false);
  paths["/openapi.json"]["get"] = op("This document", json::array(),
                                     {{"200", reply("OpenAPI 3.0", {{"type", "object"}})}}, false, false);
  paths["/v1/maps"]["get"] = op("List maps", {query_param("name", "only the map of this name")},
                                {{"200", reply("maps", {{"type", "object"}, {"properties", {{"maps", {{"type", "array"}, {"items", ref("Map")}}}}}})}},
                                false);
  paths["/v1/maps"]["post"] = op("Create a map", json::array(), {{"201", reply("created", ref("Map"))}, {"409", reply("name taken", ref("Error"))}},
                                 true, true, {{"required", true}, {"content", json_content(ref("NewMap"))}});
  paths["/v1/maps/{map}"]["get"] = op("A map", {map}, {{"200", reply("the map", ref("Map"))}}, false);
  paths["/v1/maps/{map}/sessions"]["get"] =
      op("List a map's sessions", {map, query_param("name", "only the session of this name")},
         {{"200", reply("sessions", {{"type", "object"}, {"properties", {{"sessions", {{"type", "array"}, {"items", ref("Session")}}}}}})}},
         false);
  paths["/v1/maps/{map}/sessions"]["post"] =
      op("Create a session (a drive) in a map", {map},
         {{"201", reply("created", ref("Session"))}, {"409", reply("name taken", ref("Error"))}}, true, true,
         {{"required", true}, {"content", json_content(ref("NewSession"))}});
  const std::string s = "/v1/maps/{map}/sessions/{session}";
  paths[s]["get"] = op("A session's status and progress", {map, session}, {{"200", reply("status", ref("Session"))}}, false);
  paths[s]["delete"] = op("Delete a session and all it holds (not while it is being mapped)", {map, session},
                          {{"204", {{"description", "deleted"}}}, {"409", reply("being mapped", ref("Error"))}}, true);
  paths["/v1/maps/{map}"]["delete"] =
      op("Delete a map with all its sessions (not while one is being mapped)", {map},
         {{"204", {{"description", "deleted"}}}, {"409", reply("a session is being mapped", ref("Error"))}}, true);
  paths[s + "/reprocess"]["post"] =
      op("Map a done or failed session again from its raw scans, with new config overlays", {map, session},
         {{"202", reply("processing", ref("Session"))}, {"409", reply("no raw scans kept, or wrong state", ref("Error"))}},
         true, true, {{"required", false}, {"content", json_content(ref("Reprocess"))}});
  paths[s + "/scans"]["get"] = op("What an upload must still send (resume), as seq ranges, paged",
                                  {map, session, query_param("from", "ranges from this seq on", {{"type", "integer"}}),
                                   query_param("limit", "ranges a page, 1 to 10000", {{"type", "integer"}, {"default", 1000}})},
                                  {{"200", reply("inventory", ref("ScanInventory"))}}, false);
  paths[s + "/scans/{seq}"]["put"] =
      op("Upload scan seq (idempotent: the same seq twice stores once)",
         {map, session, seq, query_param("stamp", "the scan's time, seconds", {{"type", "number"}}, true),
          query_param("format", "body format when the Content-Type does not say", enum_of({"bin", "pcd", "compact"}, "bin"))},
         {{"201", reply("stored", ref("PutScanResult"))}, {"200", reply("already stored", ref("PutScanResult"))},
          {"409", reply("the session takes no more scans", ref("Error"))}, {"415", reply("unknown body format", ref("Error"))}},
         true, true,
         {{"required", true},
          {"content", {{"application/x-kitti-bin", {{"schema", {{"type", "string"}, {"format", "binary"}}}}},
                       {"application/x-pcd", {{"schema", {{"type", "string"}, {"format", "binary"}}}}},
                       {"application/x-artslam-scan",
                        {{"schema", {{"type", "string"}, {"format", "binary"},
                                     {"description", "compact scan: 1 mm varint gaps in scan order, zstd (docs/api.md)"}}}}}}}});
  const json sensor_body = [](const char* batch) {
    return json{{"required", true},
                {"content", {{"application/json", {{"schema", ref(batch)}}},
                             {"text/x-oxts", {{"schema", {{"type", "string"},
                                                          {"description", "a line per packet: stamp then the 30 OXTS values"}}}}}}}};
  }("GpsBatch");
  paths[s + "/gps"]["post"] = op("Upload GPS fixes (idempotent per stamp)", {map, session},
                                 {{"200", reply("stored", ref("BatchResult"))}}, true, true, sensor_body);
  json imu_body = sensor_body;
  imu_body["content"]["application/json"]["schema"] = ref("ImuBatch");
  paths[s + "/imu"]["post"] = op("Upload IMU samples (idempotent per stamp)", {map, session},
                                 {{"200", reply("stored", ref("BatchResult"))}}, true, true, imu_body);
  paths[s + "/finish"]["post"] =
      op("No more uploads: process to the end and build the map", {map, session},
         {{"202", reply("processing", ref("Session"))}, {"409", reply("scans missing or wrong state", ref("Error"))}}, true,
         true, {{"required", false}, {"content", json_content(ref("Finish"))}});
  paths[s + "/trajectory"]["get"] =
      op("A session's trajectory", {map, session, traj_format, traj_version}, {{"200", trajectory_files}}, false);
  json session_export_params = {map, session};
  for (const auto& e : export_params) session_export_params.push_back(e);
  paths[s + "/export"]["get"] = op("A session's map as a file", session_export_params,
                                   {{"200", export_files}, {"409", reply("nothing to export yet", ref("Error"))}}, false);
  paths["/v1/maps/{map}/trajectory"]["get"] =
      op("Every session's trajectory, in turn", {map, session_q, traj_format, traj_version}, {{"200", trajectory_files}}, false);
  paths["/v1/maps/{map}/optimizations"]["get"] =
      op("The map-level optimisations: a session joined and the sessions around it were refined", {map},
         {{"200", reply("optimizations", ref("MapOptimizations"))}}, false);
  paths["/v1/maps/{map}/keyframes"]["get"] =
      op("Keyframes whose bounds meet a box", {map, bbox, bbox_wgs84, session_q},
         {{"200", reply("keyframes", {{"type", "object"}, {"properties", {{"keyframes", {{"type", "array"}, {"items", ref("Keyframe")}}}, {"count", {{"type", "integer"}}}}}})}},
         false);
  paths["/v1/maps/{map}/points"]["get"] =
      op("The map's points inside a box", {map, bbox, bbox_wgs84, session_q,
                                           query_param("voxel", "downsampling voxel, metres (0: every point)", {{"type", "number"}}),
                                           query_param("format", "answer format", enum_of({"pcd", "json"}, "pcd"))},
         {{"200", {{"description", "points in the map frame"},
                   {"content", {{"application/x-pcd", {{"schema", {{"type", "string"}, {"format", "binary"}}}}},
                                {"application/json", {{"schema", ref("Points")}}}}}}}},
         false);
  json map_export_params = {map, session_q};
  for (const auto& e : export_params) map_export_params.push_back(e);
  paths["/v1/maps/{map}/export"]["get"] = op("The whole map (every session) as a file", map_export_params,
                                             {{"200", export_files}, {"409", reply("nothing to export yet", ref("Error"))}}, false);
  paths["/v1/maps/{map}/loops"]["get"] =
      op("Loop closures of every session (or one)", {map, session_q}, {{"200", reply("loops", ref("Loops"))}}, false);
  paths[s + "/loops"]["get"] = op("A session's loop closures", {map, session}, {{"200", reply("loops", ref("Loops"))}}, false);
  paths[s + "/groundtruth"]["put"] =
      op("Replace the session's ground truth (line i: the LiDAR pose of scan i; made relative to the first)", {map, session},
         {{"200", reply("stored", ref("TruthStored"))}, {"415", reply("not KITTI pose text", ref("Error"))}}, true, true,
         {{"required", true},
          {"content", {{"text/x-kitti-poses", {{"schema", {{"type", "string"}, {"description", "KITTI pose lines: 12 numbers, row-major 3x4"}}}}},
                       {"text/plain", {{"schema", {{"type", "string"}}}}}}}});
  paths[s + "/report"]["get"] =
      op("The session's accuracy against its ground truth, on the scans so far", {map, session},
         {{"200", reply("report", ref("Report"))}, {"409", reply("no scan poses yet", ref("Error"))}}, false);
  paths[s + "/report/{plot}"]["get"] =
      op("A plot of the report", {map, session, path_param("plot", "a name listed in the report's plots")},
         {{"200", file_reply("SVG document", {"image/svg+xml"})}, {"409", reply("no scan poses yet", ref("Error"))}},
         false);

  return {{"openapi", "3.0.3"},
          {"info", {{"title", "ART-SLAM map server"},
                    {"version", "1"},
                    {"description", "Upload recorded drives, map them with ART-SLAM, query and export the maps. See docs/api.md."}}},
          {"servers", {{{"url", "/"}}}},
          {"security", {{{"bearer", json::array()}}}},
          {"components", {{"securitySchemes", {{"bearer", {{"type", "http"}, {"scheme", "bearer"}}}}}, {"schemas", schemas()}}},
          {"paths", paths}};
}

}  // namespace

const std::string& openapi_document() {
  static const std::string text = build().dump(1);
  return text;
}

}  // namespace artslam::api
