#include <algorithm>
#include <charconv>
#include <memory>

#include "api/bodies.hpp"
#include "api/json_codec.hpp"
#include "api/router.hpp"
#include "api/validation.hpp"

// Reading maps: trajectories, region queries (keyframes, points), exports (docs/api.md).

namespace artslam::api {

namespace {

// Answers stream from the one copy the service made: a body, or a cloud cut into chunks as it is sent, with
// the service's lease held until the last byte went (so its limit on heavy answers covers their sending).
constexpr std::size_t kChunkPoints = 8192;

void reply_download(httplib::Response& res, Download d) {
  res.status = 200;
  for (const auto& [k, v] : d.headers) res.set_header(k, v);
  if (!d.filename.empty()) res.set_header("Content-Disposition", "attachment; filename=\"" + d.filename + "\"");
  auto body = std::make_shared<const std::string>(std::move(d.body));
  res.set_content_provider(body->size(), d.content_type,
                           [body, lease = d.lease](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             return sink.write(body->data() + offset, std::min<std::size_t>(length, 1u << 20));
                           });
}

void stream_pcd(httplib::Response& res, std::shared_ptr<const RegionPoints> p) {
  auto head = std::make_shared<const std::string>(pcd_binary_header(p->cloud.size()));
  res.status = 200;
  res.set_content_provider(head->size() + 16 * p->cloud.size(), kPcdType,
                           [p, head](std::size_t offset, std::size_t, httplib::DataSink& sink) {
                             if (offset < head->size()) return sink.write(head->data() + offset, head->size() - offset);
                             const std::size_t first = (offset - head->size()) / 16;
                             const std::size_t last = std::min(p->cloud.size(), first + kChunkPoints);
                             PointCloud part;
                             part.points.assign(p->cloud.points.begin() + static_cast<std::ptrdiff_t>(first),
                                                p->cloud.points.begin() + static_cast<std::ptrdiff_t>(last));
                             if (p->cloud.has_intensity())
                               part.intensity.assign(p->cloud.intensity.begin() + static_cast<std::ptrdiff_t>(first),
                                                     p->cloud.intensity.begin() + static_cast<std::ptrdiff_t>(last));
                             const std::string bytes = encode_pcd_binary(part);
                             const std::size_t body = bytes.size() - 16 * part.size();  // after its own header
                             return sink.write(bytes.data() + body, 16 * part.size());
                           });
}

// The JSON answer of to_json(RegionPoints), written a chunk of points at a time (≈40 bytes a point, where a
// JSON document in memory costs ≈300).
void stream_json(httplib::Response& res, std::shared_ptr<const RegionPoints> p) {
  res.status = 200;
  auto next = std::make_shared<std::size_t>(0);
  res.set_chunked_content_provider("application/json", [p, next](std::size_t, httplib::DataSink& sink) {
    std::string out;
    if (*next == 0) {
      out = "{\"frame\":\"map (ENU at the map origin), metres\",\"fields\":[\"x\",\"y\",\"z\",\"intensity\"],"
            "\"count\":" + std::to_string(p->cloud.size()) + ",\"keyframes\":" + std::to_string(p->keyframes) +
            ",\"points_read\":" + std::to_string(p->points_read) + ",\"points\":[";
    }
    const std::size_t last = std::min(p->cloud.size(), *next + kChunkPoints);
    char number[32];
    const auto put = [&](float v) {
      const auto r = std::to_chars(number, number + sizeof number, v);
      out.append(number, r.ptr);
    };
    for (std::size_t i = *next; i < last; ++i) {
      const auto& q = p->cloud.points[i];
      out += i ? ",[" : "[";
      put(q.x()), out += ',', put(q.y()), out += ',', put(q.z()), out += ',';
      put(p->cloud.has_intensity() ? p->cloud.intensity[i] : 0.f);
      out += ']';
    }
    *next = last;
    if (last == p->cloud.size()) out += "]}";
    if (!sink.write(out.data(), out.size())) return false;
    if (last == p->cloud.size()) sink.done();
    return true;
  });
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
  if (r.format != "pcd" && r.format != "ply" && r.format != "las" && r.format != "bt")
    throw bad_request("parameter 'format': '" + r.format + "' is not pcd, ply, las or bt");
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

// ?version=N: one session's earlier trajectory (each session has its own versions).
std::optional<std::uint64_t> trajectory_version(const Exchange& ex, bool one_session) {
  const auto text = ex.query("version");
  if (!text) return std::nullopt;
  if (!one_session) throw bad_request("version names a version of one session's trajectory: give the session too");
  return parse_count(*text, "version");
}

}  // namespace

void bind_query_routes(Router& router, MapService& service) {
  const auto& limits = router.options();
  const std::string map = "/v1/maps/{map}";
  const std::string session = map + "/sessions/{session}";

  router.add("GET", session + "/trajectory", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.trajectory(ex.param("map"), ex.param("session"), trajectory_format(ex),
                                              trajectory_version(ex, true)));
  });
  router.add("GET", map + "/trajectory", Access::kRead, [&service](Exchange& ex) {
    const auto session = ex.query("session");
    reply_download(ex.res, service.trajectory(ex.param("map"), session, trajectory_format(ex),
                                              trajectory_version(ex, session.has_value())));
  });
  router.add("GET", map + "/optimizations", Access::kRead, [&service](Exchange& ex) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& o : service.map_optimizations(ex.param("map"))) list.push_back(to_json(o));
    reply_json(ex.res, 200, {{"optimizations", list}, {"count", list.size()}});
  });
  router.add("GET", map + "/keyframes", Access::kRead, [&service](Exchange& ex) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& k : service.region_keyframes(ex.param("map"), region_query(ex))) list.push_back(to_json(k));
    reply_json(ex.res, 200, {{"keyframes", list}, {"count", list.size()}});
  });
  router.add("GET", map + "/points", Access::kRead, [&service, &limits](Exchange& ex) {
    const std::string format = ex.query("format").value_or("pcd");
    if (format != "pcd" && format != "json") throw bad_request("parameter 'format': '" + format + "' is not pcd or json");
    const auto points = std::make_shared<const RegionPoints>(service.region_points(ex.param("map"), region_query(ex)));
    ex.res.set_header("X-Artslam-Keyframes", std::to_string(points->keyframes));
    if (format == "pcd") return stream_pcd(ex.res, points);
    if (points->cloud.size() > limits.max_json_points)
      throw payload_too_large(std::to_string(points->cloud.size()) + " points are more than a JSON answer may hold (" +
                              std::to_string(limits.max_json_points) + "); ask for format=pcd, a larger voxel or a smaller box");
    stream_json(ex.res, points);
  });
  router.add("GET", session + "/export", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.export_map(ex.param("map"), export_request(ex, ex.param("session"))));
  });
  router.add("GET", map + "/export", Access::kRead, [&service](Exchange& ex) {
    reply_download(ex.res, service.export_map(ex.param("map"), export_request(ex, std::nullopt)));
  });
}

}  // namespace artslam::api
