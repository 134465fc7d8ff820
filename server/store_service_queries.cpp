#include <map>
#include <nlohmann/json.hpp>

#include "api/errors.hpp"
#include "core/geo/geojson.hpp"
#include "core/io/trajectory_io.hpp"
#include "server/map_export.hpp"
#include "server/scratch_dir.hpp"
#include "server/store_errors.hpp"
#include "server/store_service.hpp"

// Reading maps: trajectories, region queries, exports (docs/api.md). Files are written with core's
// writers into a scratch folder of the server's, then answered.

namespace artslam::server {

namespace {

storage::BBox to_store(const api::EnuBox& b) { return {b.min, b.max}; }
storage::BBoxWgs84 to_store(const api::Wgs84Box& b) { return {b.west, b.south, b.east, b.north}; }

api::EnuBox to_api(const storage::BBox& b) { return {b.min, b.max}; }

}  // namespace

api::Download StoreService::trajectory(const std::string& map, const std::optional<std::string>& session,
                                       api::TrajectoryFormat format, std::optional<std::uint64_t> version) {
  const auto m = resolve_map(map);
  std::vector<storage::SessionInfo> sessions;
  if (session) sessions.push_back(resolve_session(m, *session));
  else sessions = answer_errors([&] { return store_.list_sessions(m.id); });
  return answer_errors([&] {
    const ScratchDir scratch(options_.scratch_dir);
    api::Download d;
    std::string stem = session ? m.name + "_" + sessions.front().name : m.name;
    if (version) stem += "_v" + std::to_string(*version);
    if (format == api::TrajectoryFormat::kGeoJson) {
      if (!m.origin) throw api::conflict("map '" + m.name + "' has no geodetic origin (no GPS fix yet): no GeoJSON");
      const EnuFrame frame(*m.origin);
      // One feature per session (core writes one drive per file): collected into one collection.
      nlohmann::json features = nlohmann::json::array();
      for (const auto& s : sessions) {
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& f : store_.optimized_frame_poses(s.id, version)) poses.push_back(f.pose);
        write_trajectory_geojson(scratch / "trajectory.geojson", poses, frame);
        auto doc = nlohmann::json::parse(read_file_bytes(scratch / "trajectory.geojson"));
        for (auto& feature : doc["features"]) {
          feature["properties"]["session"] = s.name;
          feature["properties"]["session_id"] = s.id;
          features.push_back(std::move(feature));
        }
      }
      d.content_type = "application/geo+json";
      d.filename = stem + ".geojson";
      d.body = nlohmann::json{{"type", "FeatureCollection"}, {"features", features}}.dump();
      return d;
    }
    Trajectory all;
    for (const auto& s : sessions)
      for (const auto& f : store_.optimized_frame_poses(s.id, version)) {
        all.stamps.push_back(f.stamp);
        all.poses.push_back(f.pose);
      }
    const auto file = scratch / "trajectory.txt";
    if (format == api::TrajectoryFormat::kTum) write_tum_trajectory(file, all);
    else write_kitti_trajectory(file, all);
    d.content_type = "text/plain";
    d.filename = stem + (format == api::TrajectoryFormat::kTum ? "_tum.txt" : "_kitti.txt");
    d.body = read_file_bytes(file);
    d.headers["X-Artslam-Poses"] = std::to_string(all.size());
    return d;
  });
}

std::vector<api::MapOptimizationView> StoreService::map_optimizations(const std::string& map) {
  const auto m = resolve_map(map);
  return answer_errors([&] {
    std::map<storage::SessionId, std::string> names;
    for (const auto& s : store_.list_sessions(m.id)) names[s.id] = s.name;
    std::vector<api::MapOptimizationView> out;
    for (const auto& o : store_.map_optimizations(m.id)) {
      api::MapOptimizationView v;
      v.id = o.id;
      v.session_id = o.session;
      v.session = names[o.session];
      v.state = std::string(storage::to_string(o.state));
      v.sessions = o.sessions;
      v.free_keyframes = o.free_keyframes;
      v.fixed_keyframes = o.fixed_keyframes;
      v.edges = o.edges;
      v.iterations = static_cast<std::uint64_t>(o.iterations);
      v.links = o.links;
      v.ms = o.ms;
      v.max_shift_m = o.max_shift;
      v.requested_at = o.requested_at;
      v.finished_at = o.finished_at;
      v.error = o.error;
      out.push_back(std::move(v));
    }
    return out;
  });
}

std::vector<api::KeyframeView> StoreService::region_keyframes(const std::string& map, const api::RegionQuery& query) {
  const auto m = resolve_map(map);
  std::optional<storage::SessionId> session;
  if (query.session) session = resolve_session(m, *query.session).id;
  return answer_errors([&] {
    const auto hits = query.enu ? store_.keyframes_in_box(m.id, to_store(*query.enu), session)
                                : store_.keyframes_in_box(m.id, to_store(*query.wgs84), session);
    std::vector<api::KeyframeView> out;
    for (const auto& k : hits) out.push_back({k.session_id, k.id, k.scan_seq, k.stamp, k.optimized, k.points, to_api(k.bounds)});
    return out;
  });
}

api::RegionPoints StoreService::region_points(const std::string& map, const api::RegionQuery& query) {
  const auto m = resolve_map(map);
  storage::PointsOptions o;
  if (query.session) o.session = resolve_session(m, *query.session).id;
  o.voxel = query.voxel;
  auto lease = heavy_lease();
  auto points = answer_errors([&] {
    return query.enu ? store_.points_in_box(m.id, to_store(*query.enu), o) : store_.points_in_box(m.id, to_store(*query.wgs84), o);
  });
  if (points.cloud.size() > options_.max_answer_points)
    throw api::payload_too_large(std::to_string(points.cloud.size()) + " points are more than one answer may hold (" +
                                 std::to_string(options_.max_answer_points) + "); ask for a larger voxel or a smaller box");
  return api::RegionPoints{std::move(points.cloud), points.keyframes, points.points_read, std::move(lease)};
}

api::Download StoreService::export_map(const std::string& map, const api::ExportRequest& request) {
  ExportScope scope;
  scope.map = resolve_map(map);
  if (request.session) scope.session = resolve_session(scope.map, *request.session).id;
  scope.voxel = request.voxel.value_or(options_.base_config.map.voxel_resolution);
  if (request.enu) scope.enu = to_store(*request.enu);
  if (request.wgs84) scope.wgs84 = to_store(*request.wgs84);
  scope.max_points = options_.max_answer_points;
  auto lease = heavy_lease();
  auto d = answer_errors([&] { return build_export(store_, scope, request, options_.base_config.map, options_.scratch_dir); });
  d.lease = std::move(lease);
  return d;
}

}  // namespace artslam::server
