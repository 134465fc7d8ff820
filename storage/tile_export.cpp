#include "storage/tile_export.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/io/cloud_io.hpp"
#include "core/map/georeferenced_export.hpp"

namespace artslam::storage {

namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

TileExportReport export_tiles(const MapStore& store, MapId map, const BBox& box, double size,
                              std::optional<SessionId> session, const std::string& format,
                              const std::filesystem::path& dir) {
  if (!(size > 0) || !std::isfinite(size)) throw StoreError("a tile size must be a positive number of metres", StoreErrc::kInvalid);
  if (format != "pcd" && format != "las") throw StoreError("tiles are pcd or las, not '" + format + "'", StoreErrc::kInvalid);
  const MapInfo info = store.get_map(map);
  std::filesystem::create_directories(dir);
  // Which keyframes reach which tile (their map-frame bounds within the box).
  std::map<std::pair<long long, long long>, std::vector<KeyframeSummary>> tiles;
  for (const KeyframeSummary& k : store.keyframes_in_box(map, box, session)) {
    const Eigen::Vector3d lo = k.bounds.min.cwiseMax(box.min), hi = k.bounds.max.cwiseMin(box.max);
    for (auto ix = static_cast<long long>(std::floor(lo.x() / size)); ix <= static_cast<long long>(std::floor(hi.x() / size)); ++ix)
      for (auto iy = static_cast<long long>(std::floor(lo.y() / size)); iy <= static_cast<long long>(std::floor(hi.y() / size)); ++iy)
        tiles[{ix, iy}].push_back(k);
  }
  TileExportReport report;
  std::ofstream meta(dir / "pointcloud_map_metadata.yaml");
  meta << "x_resolution: " << number(size) << "\ny_resolution: " << number(size) << "\n";
  for (const auto& [key, keyframes] : tiles) {
    const double x0 = static_cast<double>(key.first) * size, y0 = static_cast<double>(key.second) * size;
    PointCloud cloud;
    for (const KeyframeSummary& k : keyframes) {
      const auto record = store.get_keyframe(k.session_id, k.id);
      if (!record || !record->keyframe->cloud) continue;
      ++report.keyframes_read;
      const PointCloud& c = *record->keyframe->cloud;
      for (std::size_t i = 0; i < c.size(); ++i) {
        const Eigen::Vector3d p = record->optimized * c.points[i].cast<double>();
        if (!box.contains(p) || std::floor(p.x() / size) != static_cast<double>(key.first) ||
            std::floor(p.y() / size) != static_cast<double>(key.second))
          continue;
        cloud.points.push_back(p.cast<float>());
        cloud.intensity.push_back(c.has_intensity() ? c.intensity[i] : 0.f);
      }
    }
    if (cloud.empty()) continue;
    const std::string name = "tile_" + number(x0) + "_" + number(y0) + "." + format;
    if (format == "pcd") {
      write_pcd(dir / name, cloud, PcdEncoding::kBinary);
    } else {
      MapCloud points;
      for (std::size_t i = 0; i < cloud.size(); ++i) points.points.push_back(cloud.points[i].cast<double>());
      points.intensity = cloud.intensity;
      write_georeferenced_las(dir / name, CrsCloud{enu_crs(), info.origin.value_or(GeoPoint{}), std::move(points)},
                              info.origin.has_value());
    }
    meta << name << ": [" << number(x0) << ", " << number(y0) << "]\n";
    report.files.push_back(name);
    report.points += cloud.size();
    ++report.tiles;
  }
  std::ofstream projector(dir / "map_projector_info.yaml");
  if (info.origin)
    projector << "projector_type: LocalCartesian\nvertical_datum: WGS84\nmap_origin:\n  latitude: "
              << number(info.origin->latitude) << "\n  longitude: " << number(info.origin->longitude)
              << "\n  altitude: " << number(info.origin->altitude) << "\n";
  else
    projector << "projector_type: Local\n";
  meta.close();
  projector.close();
  if (!meta || !projector) throw StoreError("cannot write the tile metadata in " + dir.string(), StoreErrc::kInvalid);
  return report;
}

}  // namespace artslam::storage
