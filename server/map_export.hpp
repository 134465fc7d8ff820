#pragma once
#include <limits>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/config/slam_config.hpp"
#include "storage/map_store.hpp"

namespace artslam::server {

// What an export covers: the map (or one session of it), all of it or the points in a box.
struct ExportScope {
  storage::MapInfo map;
  std::optional<storage::SessionId> session;
  std::optional<storage::BBox> enu;  // neither box: everything
  std::optional<storage::BBoxWgs84> wgs84;
  double voxel = 0;  // m; > 0: points merged on this grid (0: every keyframe point)
  std::size_t max_points = std::numeric_limits<std::size_t>::max();  // more: 413
};

// Builds the file of an export (PCD or PLY in ENU, UTM or ECEF; OctoMap .bt) into `dir` with core's
// writers (core/map/georeferenced_export.hpp, octomap_export.hpp) and answers it as a download: the same
// files `artslam export` writes from a store (points from the region query, the octree from the
// keyframes whose bounds meet the box). A georeferenced PCD's sidecar travels in the X-Artslam-Georef header.
// Throws ApiError conflict when there is nothing to export, or a CRS needs an origin the map lacks.
api::Download build_export(const storage::MapStore& store, const ExportScope& scope, const api::ExportRequest& request,
                           const MapConfig& config, const std::filesystem::path& dir);

}  // namespace artslam::server
