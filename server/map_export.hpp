#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/config/slam_config.hpp"
#include "storage/map_store.hpp"

namespace artslam::server {

// Which keyframes an export or a region covers: every keyframe of the chosen sessions, or (with a box)
// those whose bounds meet it, with the points cropped to it.
struct ExportScope {
  storage::MapInfo map;
  std::vector<storage::SessionId> sessions;  // in id order
  std::optional<storage::BBox> enu;
  std::optional<storage::BBoxWgs84> wgs84;
};

// Builds the file of an export (PCD or PLY in ENU, UTM or ECEF; OctoMap .bt) into `dir` with core's
// writers (core/map/georeferenced_export.hpp, octomap_export.hpp) and answers it as a download: the same
// files `artslam run` writes. A georeferenced PCD's sidecar travels in the X-Artslam-Georef header.
// Throws ApiError conflict when there is nothing to export, or a CRS needs an origin the map lacks.
api::Download build_export(const storage::MapStore& store, const ExportScope& scope, const api::ExportRequest& request,
                           const MapConfig& config, const std::filesystem::path& dir);

}  // namespace artslam::server
