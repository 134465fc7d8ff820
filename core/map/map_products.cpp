#include "core/map/map_products.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/geo/geojson.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/ply_double.hpp"
#include "core/map/georeferenced_export.hpp"
#include "core/map/voxel_map.hpp"

namespace artslam {

namespace {

class Stopwatch {
 public:
  double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The float cloud of map.pcd: the same numbers VoxelMap::cloud() gives.
PointCloud to_float(const MapCloud& map) {
  PointCloud out;
  out.points.reserve(map.size());
  for (const auto& p : map.points) out.points.push_back(p.cast<float>());
  out.intensity = map.intensity;
  return out;
}

}  // namespace

MapProductsInput map_products_input(std::vector<KeyframeConstPtr> keyframes, std::vector<Eigen::Isometry3d> poses,
                                    std::vector<Eigen::Isometry3d> scan_poses, std::optional<EnuFrame> frame) {
  if (keyframes.size() != poses.size())
    throw std::invalid_argument("map products: " + std::to_string(keyframes.size()) + " keyframes but " +
                                std::to_string(poses.size()) + " poses");
  MapProductsInput input;
  input.keyframe_poses = std::move(poses);
  input.keyframe_cloud = [kfs = std::move(keyframes)](std::size_t i) { return kfs[i] ? kfs[i]->cloud : nullptr; };
  input.scan_poses = std::move(scan_poses);
  input.frame = std::move(frame);
  return input;
}

MapProductsReport write_map_products(const std::filesystem::path& dir, const MapProductsInput& input,
                                     const MapConfig& config) {
  std::filesystem::create_directories(dir);
  MapProductsReport report;

  // One pass over the keyframes feeds both the voxel map and the octree: a store loads each cloud once.
  std::optional<VoxelMap> voxels(std::in_place, config.voxel_resolution);
  std::optional<OccupancyOctree> octree;
  if (config.write_octomap) octree.emplace(config.octomap_resolution, config.octomap_max_range);
  double voxel_ms = 0, octree_ms = 0;
  std::size_t missing = 0;
  for (std::size_t i = 0; i < input.keyframe_poses.size(); ++i) {
    const PointCloudConstPtr cloud = input.keyframe_cloud ? input.keyframe_cloud(i) : nullptr;
    if (!cloud) {
      ++missing;
      continue;
    }
    const Stopwatch v;
    voxels->add(*cloud, input.keyframe_poses[i]);
    voxel_ms += v.ms();
    const Stopwatch o;
    if (octree) octree->insert(*cloud, input.keyframe_poses[i]);
    octree_ms += o.ms();
    ++report.keyframes;
  }
  if (missing) report.notes.push_back(std::to_string(missing) + " keyframes without a cloud were skipped");
  report.map_points = voxels->size();
  report.stages_ms = {{"voxel_map", voxel_ms}};
  if (octree) report.stages_ms.emplace_back("octree", octree_ms);
  report.octree_ms_per_keyframe = octree && report.keyframes ? octree_ms / static_cast<double>(report.keyframes) : 0.0;

  const auto timed = [&](const std::filesystem::path& file, const std::string& crs, const auto& write) {
    const Stopwatch w;
    const std::size_t count = write();
    report.products.push_back({file, crs, count, w.ms()});
  };
  if (octree) {
    timed(dir / "map.bt", "map", [&] {
      octree->write_binary(dir / "map.bt");
      return report.octree_leaves = octree->leaves();
    });
    report.octree = octree->stats();
    if (report.octree.skipped_points)
      report.notes.push_back("octree: " + std::to_string(report.octree.skipped_points) +
                             " points outside its cube (±" + std::to_string(octree->half_extent()) +
                             " m around the map origin) skipped, " +
                             std::to_string(report.octree.skipped_keyframes) + " keyframes entirely");
    octree.reset();  // freed before the clouds are made: the largest things never live at once
  }
  const MapCloud map = voxels->centroids();
  voxels.reset();
  timed(dir / "map.pcd", "map", [&] {
    write_pcd(dir / "map.pcd", to_float(map), PcdEncoding::kBinaryCompressed);
    return map.size();
  });
  timed(dir / "map.ply", "map", [&] {
    write_ply_double(dir / "map.ply", map, {"ART-SLAM map, map frame, metres"});
    return map.size();
  });
  if (!input.frame) return report;

  const EnuFrame& frame = *input.frame;
  for (const CrsKind kind : {CrsKind::kEnu, CrsKind::kUtm, CrsKind::kEcef}) {
    const std::string name(to_string(kind));
    std::optional<CrsTransform> transform;
    try {
      transform.emplace(frame, kind);
    } catch (const std::invalid_argument& e) {  // UTM in the polar caps
      report.notes.push_back("no " + name + " exports: " + e.what());
      continue;
    }
    const Stopwatch c;
    const CrsCloud cloud = convert_map_cloud(map, *transform);
    report.stages_ms.emplace_back("convert_" + name, c.ms());
    const auto stem = dir / ("map_" + name);
    timed(stem.string() + ".pcd", name, [&] { return write_georeferenced_pcd(stem.string() + ".pcd", cloud).points; });
    timed(stem.string() + ".ply", name, [&] { return write_georeferenced_ply(stem.string() + ".ply", cloud).points; });
    // The GIS tools' format, in the CRS they map in.
    if (kind == CrsKind::kUtm)
      timed(stem.string() + ".las", name, [&] { return write_georeferenced_las(stem.string() + ".las", cloud).points; });
  }
  if (!input.scan_poses.empty())
    timed(dir / "trajectory.geojson", "wgs84", [&] {
      write_trajectory_geojson(dir / "trajectory.geojson", input.scan_poses, frame);
      return input.scan_poses.size();
    });
  const Eigen::Isometry3d first = !input.scan_poses.empty()       ? input.scan_poses.front()
                                  : !input.keyframe_poses.empty() ? input.keyframe_poses.front()
                                                                  : Eigen::Isometry3d::Identity();
  timed(dir / "georef.json", "enu", [&] {
    write_georef_json(dir / "georef.json", frame, first);
    return std::size_t{0};
  });
  return report;
}

std::string map_products_json(const MapProductsReport& report) {
  nlohmann::json products = nlohmann::json::array();
  for (const auto& p : report.products)
    products.push_back({{"file", p.file.filename().string()}, {"crs", p.crs}, {"count", p.count}, {"ms", p.ms}});
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& [name, ms] : report.stages_ms) stages[name + "_ms"] = ms;
  const nlohmann::json j = {
      {"products", products},
      {"stages", stages},
      {"keyframes", report.keyframes},
      {"map_points", report.map_points},
      {"octree",
       {{"leaves", report.octree_leaves},
        {"rays", report.octree.rays},
        {"ms_per_keyframe", report.octree_ms_per_keyframe},
        {"skipped_points", report.octree.skipped_points},
        {"skipped_keyframes", report.octree.skipped_keyframes}}},
      {"notes", report.notes}};
  return j.dump();
}

}  // namespace artslam
