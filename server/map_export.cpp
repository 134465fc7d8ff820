#include "server/map_export.hpp"

#include "api/errors.hpp"
#include "core/geo/crs.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/ply_double.hpp"
#include "core/map/georeferenced_export.hpp"
#include "core/map/octomap_export.hpp"
#include "server/scratch_dir.hpp"

namespace artslam::server {

namespace {

std::vector<storage::KeyframeSummary> keyframes_of(const storage::MapStore& store, const ExportScope& scope) {
  if (scope.wgs84) return store.keyframes_in_box(scope.map.id, *scope.wgs84, scope.session);
  return store.keyframes_in_box(scope.map.id, scope.enu.value_or(storage::BBox{}), scope.session);
}

storage::RegionPoints points_of(const storage::MapStore& store, const ExportScope& scope) {
  storage::PointsOptions o;
  o.session = scope.session;
  o.voxel = scope.voxel;
  if (scope.wgs84) return store.points_in_box(scope.map.id, *scope.wgs84, o);
  return store.points_in_box(scope.map.id, scope.enu.value_or(storage::BBox{}), o);
}

}  // namespace

api::Download build_export(const storage::MapStore& store, const ExportScope& scope, const api::ExportRequest& request,
                           const MapConfig& config, const std::filesystem::path& dir) {
  const auto kfs = keyframes_of(store, scope);
  if (kfs.empty())
    throw api::conflict("map '" + scope.map.name + "' has no keyframes" +
                        (scope.enu || scope.wgs84 ? std::string(" in that box") : std::string(" yet")) +
                        ": nothing to export");
  const ScratchDir scratch(dir);
  api::Download d;
  const std::string stem = "map_" + scope.map.name + (request.format == "bt" ? "" : "_" + request.crs);
  if (request.format == "bt") {
    // Occupancy needs the rays: each keyframe from its own pose.
    OccupancyOctree octree(config.octomap_resolution, config.octomap_max_range);
    for (const auto& k : kfs)
      if (const auto record = store.get_keyframe(k.session_id, k.id); record && record->keyframe && record->keyframe->cloud)
        octree.insert(*record->keyframe->cloud, record->optimized);
    octree.write_binary(scratch / "map.bt");
    d.content_type = "application/octet-stream";
    d.filename = stem + ".bt";
    d.body = read_file_bytes(scratch / "map.bt");
    d.headers["X-Artslam-Leaves"] = std::to_string(octree.leaves());
    return d;
  }
  auto region = points_of(store, scope);
  if (region.cloud.size() > scope.max_points)
    throw api::payload_too_large(std::to_string(region.cloud.size()) + " points are more than one export may hold (" +
                                 std::to_string(scope.max_points) + "); ask for a larger voxel or a smaller box");
  MapCloud points;
  points.points.reserve(region.cloud.size());
  for (const auto& p : region.cloud.points) points.points.push_back(p.cast<double>());
  points.intensity = std::move(region.cloud.intensity);
  region.cloud = PointCloud{};  // one copy at a time
  if (request.crs != "enu" && !scope.map.origin)
    throw api::conflict("map '" + scope.map.name + "' has no geodetic origin (no GPS fix yet): only crs=enu exports");
  d.filename = stem + "." + request.format;
  d.headers["X-Artslam-Points"] = std::to_string(points.size());
  if (!scope.map.origin && request.format == "las") {  // not anchored: LAS without a CRS, map-frame coordinates
    const auto exported = write_georeferenced_las(scratch / "map.las", CrsCloud{enu_crs(), GeoPoint{}, std::move(points)}, false);
    d.content_type = "application/vnd.las";
    d.body = read_file_bytes(exported.file);
    return d;
  }
  if (!scope.map.origin) {  // the map frame is not anchored: plain files in it
    if (request.format == "pcd") {
      PointCloud cloud;
      for (std::size_t i = 0; i < points.size(); ++i) {
        cloud.points.push_back(points.points[i].cast<float>());
        cloud.intensity.push_back(points.has_intensity() ? points.intensity[i] : 0.f);
      }
      write_pcd(scratch / "map.pcd", cloud, PcdEncoding::kBinaryCompressed);
    } else {
      write_ply_double(scratch / "map.ply", points, {"ART-SLAM map, map frame (no geodetic origin), metres"});
    }
    d.content_type = request.format == "pcd" ? "application/x-pcd" : "application/x-ply";
    d.body = read_file_bytes(scratch / (request.format == "pcd" ? "map.pcd" : "map.ply"));
    return d;
  }
  const EnuFrame frame(*scope.map.origin);
  CrsKind kind = CrsKind::kEnu;
  if (request.crs == "utm") kind = CrsKind::kUtm;
  if (request.crs == "ecef") kind = CrsKind::kEcef;
  std::optional<CrsTransform> transform;
  try {
    transform.emplace(frame, kind);
  } catch (const std::invalid_argument& e) {  // UTM in the polar caps
    throw api::conflict(std::string("no ") + request.crs + " export for this map: " + e.what());
  }
  const CrsCloud cloud = convert_map_cloud(points, *transform);
  if (request.format == "pcd") {
    const auto exported = write_georeferenced_pcd(scratch / "map.pcd", cloud);
    d.content_type = "application/x-pcd";
    d.body = read_file_bytes(exported.file);
    std::string sidecar = read_file_bytes(exported.sidecar);
    std::erase(sidecar, '\n');  // one header line
    d.headers["X-Artslam-Georef"] = sidecar;
  } else if (request.format == "las") {
    const auto exported = write_georeferenced_las(scratch / "map.las", cloud);
    d.content_type = "application/vnd.las";
    d.body = read_file_bytes(exported.file);
    d.headers["X-Artslam-Max-Rounding-M"] = std::to_string(exported.max_rounding_m);
  } else {
    const auto exported = write_georeferenced_ply(scratch / "map.ply", cloud);
    d.content_type = "application/x-ply";
    d.body = read_file_bytes(exported.file);
  }
  return d;
}

}  // namespace artslam::server
