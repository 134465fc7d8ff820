#include "api/bodies.hpp"
#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"
#include "core/types/sensor_checks.hpp"

// A session's uploads: scans (idempotent per seq), GPS and IMU (idempotent per stamp), the inventory a
// resumed upload asks for, and finish (docs/api.md).

namespace artslam::api {

namespace {

void check_size(const httplib::Request& req, std::size_t limit, const char* what) {
  if (req.body.size() > limit)
    throw payload_too_large(std::string(what) + " bodies may hold at most " + std::to_string(limit) + " bytes, this one has " +
                            std::to_string(req.body.size()));
}

// GPS and IMU come as JSON ({"fixes": [...]}, {"samples": [...]}) or as OXTS text lines.
template <class T>
std::vector<T> sensor_batch(const Exchange& ex, std::size_t limit, std::vector<T> (*from_json)(const nlohmann::json&),
                            std::vector<T> (*from_oxts)(std::string_view)) {
  check_size(ex.req, limit, "GPS/IMU");
  const std::string type = ex.req.get_header_value("Content-Type");
  if (media_type_is(type, kOxtsType)) return from_oxts(ex.req.body);
  if (is_json_type(type) || type.empty()) return from_json(json_body(ex.req, limit));
  throw unsupported_media_type("GPS/IMU bodies are application/json or " + std::string(kOxtsType) + ", not '" +
                               type + "'");
}

}  // namespace

void bind_session_routes(Router& router, MapService& service) {
  const auto& limits = router.options();
  const std::string session = "/v1/maps/{map}/sessions/{session}";

  router.add("PUT", session + "/scans/{seq}", Access::kWrite, [&service, &limits](Exchange& ex) {
    check_size(ex.req, limits.max_scan_bytes, "scan");
    const std::uint64_t seq = parse_count(ex.param("seq"), "seq");
    if (seq >= kMaxScansPerSession)
      throw bad_request("seq " + std::to_string(seq) + " is beyond the largest a session may hold (" +
                        std::to_string(kMaxScansPerSession - 1) + ")");
    const auto stamp_text = ex.query("stamp");
    if (!stamp_text) throw bad_request("parameter 'stamp' (the scan's time in seconds) is missing");
    const double stamp = parse_number(*stamp_text, "stamp");
    if (const auto problem = stamp_problem(stamp)) throw bad_request("parameter 'stamp': " + *problem);
    const CloudFormat format = scan_body_format(ex.req.get_header_value("Content-Type"), ex.query("format"));
    const ScanUpload upload = decode_scan_body(ex.req.body, format, seq, stamp);
    const PutScanResult result = service.put_scan(ex.param("map"), ex.param("session"), upload);
    reply_json(ex.res, result.stored ? 201 : 200, to_json(result));
  }, limits.max_scan_bytes);
  router.add("GET", session + "/scans", Access::kRead, [&service](Exchange& ex) {
    InventoryPage page;
    if (const auto from = ex.query("from")) page.from = parse_count(*from, "from");
    if (const auto limit = ex.query("limit")) page.limit = parse_count(*limit, "limit");
    if (page.limit < 1 || page.limit > InventoryPage::kMaxLimit)
      throw bad_request("parameter 'limit' must be 1 to " + std::to_string(InventoryPage::kMaxLimit) + " ranges");
    reply_json(ex.res, 200, to_json(service.scan_inventory(ex.param("map"), ex.param("session"), page)));
  });
  router.add("POST", session + "/gps", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto fixes = sensor_batch<GpsFix>(ex, limits.max_json_bytes, gps_batch_from_json, gps_from_oxts_text);
    const std::size_t added = service.put_gps(ex.param("map"), ex.param("session"), fixes);
    reply_json(ex.res, 200, {{"received", fixes.size()}, {"new", added}});
  });
  router.add("POST", session + "/imu", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto samples = sensor_batch<ImuSample>(ex, limits.max_json_bytes, imu_batch_from_json, imu_from_oxts_text);
    const std::size_t added = service.put_imu(ex.param("map"), ex.param("session"), samples);
    reply_json(ex.res, 200, {{"received", samples.size()}, {"new", added}});
  });
  router.add("POST", session + "/finish", Access::kWrite, [&service, &limits](Exchange& ex) {
    const auto request = finish_from_json(json_body(ex.req, limits.max_json_bytes));
    reply_json(ex.res, 202, to_json(service.finish(ex.param("map"), ex.param("session"), request)));
  });
}

}  // namespace artslam::api
