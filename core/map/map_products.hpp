#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/geo/enu_frame.hpp"
#include "core/map/octomap_export.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// What the map products are made from: the keyframes (clouds in their sensor frames) at their optimised
// map-frame poses, every scan's pose for the trajectory, and the map frame's anchor on the Earth if there
// is one (GPS: the map frame is ENU at `frame`'s origin).
struct MapProductsInput {
  std::vector<Eigen::Isometry3d> keyframe_poses;  // map frame, by keyframe index
  // The cloud of keyframe i, asked for once (a store may load it on demand); null: skipped.
  std::function<PointCloudConstPtr(std::size_t)> keyframe_cloud;
  std::vector<Eigen::Isometry3d> scan_poses;  // LiDAR pose of every scan in order, map frame; may be empty
  std::optional<EnuFrame> frame;
};

// The input for keyframes held in memory (an OfflineRun's).
MapProductsInput map_products_input(std::vector<KeyframeConstPtr> keyframes, std::vector<Eigen::Isometry3d> poses,
                                    std::vector<Eigen::Isometry3d> scan_poses = {},
                                    std::optional<EnuFrame> frame = std::nullopt);

struct MapProduct {
  std::filesystem::path file;
  std::string crs;          // map | enu | utm | ecef
  std::size_t count = 0;    // points (clouds), leaves (octree), vertices (trajectory)
  double ms = 0;            // writing it (the CRS conversion is a stage of its own)
};

struct MapProductsReport {
  std::vector<MapProduct> products;
  std::vector<std::pair<std::string, double>> stages_ms;  // voxel_map, octree, convert_utm, ...
  std::size_t keyframes = 0;
  std::size_t map_points = 0;  // occupied voxels of the merged map
  OctreeStats octree;
  std::size_t octree_leaves = 0;     // after pruning
  double octree_ms_per_keyframe = 0;
  std::vector<std::string> notes;    // what was skipped and why
};

// Writes the map products into `dir` (created if missing), in one pass over the keyframes:
//   map.pcd   the merged map (VoxelMap at config.voxel_resolution: memory follows the occupied voxels),
//             float32 in the map frame, as before
//   map.ply   the same points with double coordinates (with a frame: the same file as map_enu.ply)
//   map.bt    OctoMap occupancy (config.octomap_resolution, rays cut at config.octomap_max_range), unless
//             config.write_octomap is false
// and with a frame (the map frame is ENU at its origin):
//   map_enu.pcd(+.json) map_enu.ply   map_utm.pcd(+.json) map_utm.ply   map_ecef.pcd(+.json) map_ecef.ply
//   trajectory.geojson (if scan_poses is not empty)   georef.json
// PCD sidecars and PLY layouts: core/map/georeferenced_export.hpp, docs/map-products.md.
MapProductsReport write_map_products(const std::filesystem::path& dir, const MapProductsInput& input,
                                     const MapConfig& config);

// The report as JSON text (for report.json).
std::string map_products_json(const MapProductsReport& report);

}  // namespace artslam
