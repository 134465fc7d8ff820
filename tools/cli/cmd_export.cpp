#include <iostream>
#include <sstream>

#include "core/geo/crs.hpp"
#include "core/map/georeferenced_export.hpp"
#include "core/config/slam_config.hpp"
#include "core/map/octomap_export.hpp"
#include "storage/las_export.hpp"
#include "storage/open_map_store.hpp"
#include "storage/tile_export.hpp"
#include "tools/cli/commands.hpp"

namespace artslam::cli {

namespace {

namespace fs = std::filesystem;
using namespace artslam::storage;

struct ExportOptions {
  std::string store, map, session, format = "pcd", crs = "enu", bbox, bbox_wgs84, output;
  double voxel = 0.0;
  double tiles = 0.0;  // > 0: square tiles of this size (m) into the output folder
};

std::vector<double> numbers(const std::string& text, const std::string& flag, std::size_t min, std::size_t max) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CLI::ValidationError(flag, "'" + item + "' is not a number");
    }
  }
  if (out.size() < min || out.size() > max)
    throw CLI::ValidationError(flag, "expected " + std::to_string(min) + (min == max ? "" : " or " + std::to_string(max)) +
                                         " comma-separated numbers, got " + std::to_string(out.size()));
  return out;
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  auto* cmd = app.add_subcommand("export", "Export a map (or a region of it) from a map store");
  cmd->add_option("--store", o->store, "Map store: a SQLite file (or sqlite:FILE)")->required();
  cmd->add_option("--map", o->map, "Map name")->required();
  cmd->add_option("--session", o->session, "Only this session (default: every session of the map)");
  cmd->add_option("--format", o->format, "pcd | ply | las | bt")->check(CLI::IsMember({"pcd", "ply", "las", "bt"}))->capture_default_str();
  cmd->add_option("--crs", o->crs, "enu | utm | ecef (pcd, ply and las)")->check(CLI::IsMember({"enu", "utm", "ecef"}))->capture_default_str();
  auto* enu_box = cmd->add_option("--bbox", o->bbox, "xmin,ymin,xmax,ymax[,zmin,zmax] in the map's ENU frame, metres");
  cmd->add_option("--bbox-wgs84", o->bbox_wgs84, "west,south,east,north in degrees (longitude first, as GeoJSON)")
      ->excludes(enu_box);
  cmd->add_option("--tiles", o->tiles,
                  "Square tiles of this size in metres (map frame), PCD or LAS, into the folder -o, with Autoware's "
                  "pointcloud_map_metadata.yaml and map_projector_info.yaml")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--voxel", o->voxel, "Voxel size in metres for downsampling (0 = none)")->check(CLI::NonNegativeNumber);
  cmd->add_option("-o,--output", o->output, "Output file")->required();
  cmd->callback([o] {
    StoreOptions options;
    options.create_if_missing = false;
    const auto opened = open_map_store(o->store, options);
    const MapStore& store = *opened;
    const auto map = store.find_map(o->map);
    if (!map) throw std::runtime_error("store " + o->store + " has no map '" + o->map + "'");
    PointsOptions points;
    points.voxel = o->voxel;
    if (!o->session.empty()) {
      const auto s = store.find_session(map->id, o->session);
      if (!s) throw std::runtime_error("map '" + o->map + "' has no session '" + o->session + "'");
      points.session = s->id;
    }
    BBox box;
    if (!o->bbox.empty()) {
      const auto v = numbers(o->bbox, "--bbox", 4, 6);
      if (v.size() == 5) throw CLI::ValidationError("--bbox", "expected 4 or 6 numbers");
      box = v.size() == 4 ? BBox::xy(v[0], v[1], v[2], v[3]) : BBox::xyz(v[0], v[1], v[4], v[2], v[3], v[5]);
    }
    const CrsKind kind = o->crs == "utm" ? CrsKind::kUtm : o->crs == "ecef" ? CrsKind::kEcef : CrsKind::kEnu;
    if (o->tiles > 0) {
      if (o->format != "pcd" && o->format != "las") throw CLI::ValidationError("--tiles", "tiles are pcd or las");
      if (kind != CrsKind::kEnu || o->voxel > 0 || !o->bbox_wgs84.empty())
        throw CLI::ValidationError("--tiles", "tiles are in the map frame (--crs enu), without --voxel or --bbox-wgs84");
      const TileExportReport r = export_tiles(store, map->id, box, o->tiles, points.session, o->format, o->output);
      std::cout << "export: " << r.tiles << " tiles of " << o->tiles << " m, " << r.points << " points -> "
                << o->output << "/ (pointcloud_map_metadata.yaml, map_projector_info.yaml)\n";
      return;
    }
    if (o->format == "las" && o->voxel == 0 && o->bbox_wgs84.empty()) {
      // Streamed from the store keyframe by keyframe, each point with its session and scan time.
      const LasExportReport r = export_las(store, map->id, box, kind, points.session, o->output);
      std::cout << "export: " << r.keyframes << " keyframes, " << r.points << " points ("
                << crs_for(kind, map->origin.value_or(GeoPoint{})).name << ") -> " << o->output << ", largest rounding "
                << r.max_rounding_m * 1000 << " mm, " << static_cast<double>(r.points) / std::max(r.seconds, 1e-9) / 1e6
                << " M points/s\n";
      return;
    }
    RegionPoints region;
    if (!o->bbox_wgs84.empty()) {
      const auto v = numbers(o->bbox_wgs84, "--bbox-wgs84", 4, 4);
      region = store.points_in_box(map->id, BBoxWgs84{v[0], v[1], v[2], v[3]}, points);
    } else {
      region = store.points_in_box(map->id, box, points);
    }
    const fs::path out = o->output;
    if (o->format == "bt") {
      // Occupancy needs the rays: each keyframe in the box from its own pose.
      const MapConfig defaults;
      OccupancyOctree tree(defaults.octomap_resolution, defaults.octomap_max_range);
      std::size_t n = 0;
      const auto keyframes = o->bbox_wgs84.empty()
                                 ? store.keyframes_in_box(map->id, box, points.session)
                                 : store.keyframes_in_box(map->id, [&] {
                                     const auto v = numbers(o->bbox_wgs84, "--bbox-wgs84", 4, 4);
                                     return BBoxWgs84{v[0], v[1], v[2], v[3]};
                                   }(), points.session);
      for (const auto& kf : keyframes) {
        const auto record = store.get_keyframe(kf.session_id, kf.id);
        if (record) tree.insert(*record->keyframe->cloud, record->optimized), ++n;
      }
      tree.write_binary(out);
      std::cout << "export: " << n << " keyframes -> " << tree.leaves() << " octree leaves -> " << out.string() << '\n';
      return;
    }
    MapCloud cloud;
    cloud.points.reserve(region.cloud.size());
    for (const auto& p : region.cloud.points) cloud.points.push_back(p.cast<double>());
    cloud.intensity = region.cloud.intensity;
    if (kind != CrsKind::kEnu && !map->origin)
      throw std::runtime_error("map '" + o->map + "' has no origin on the Earth (no GPS yet): only --crs enu");
    const GeoPoint origin = map->origin.value_or(GeoPoint{});
    const CrsTransform transform(EnuFrame(origin), kind);
    const CrsCloud converted = convert_map_cloud(cloud, transform);
    const ExportedCloud written = o->format == "ply"   ? write_georeferenced_ply(out, converted)
                                  : o->format == "las" ? write_georeferenced_las(out, converted, map->origin.has_value())
                                                       : write_georeferenced_pcd(out, converted);
    std::cout << "export: " << region.keyframes << " keyframes, " << written.points << " points ("
              << converted.crs.name << ") -> " << out.string()
              << (written.sidecar.empty() ? "" : " + " + written.sidecar.filename().string());
    if (o->format == "las") std::cout << ", largest rounding " << written.max_rounding_m * 1000 << " mm";
    std::cout << '\n';
  });
}

}  // namespace artslam::cli
