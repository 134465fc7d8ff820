#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "storage/map_store.hpp"

namespace artslam::storage {

struct TileExportReport {
  std::size_t tiles = 0, points = 0, keyframes_read = 0;
  std::vector<std::string> files;  // in the metadata's order
};

// A map (or one session of it) in a box as square tiles of `size` metres in the map frame (ENU at the map origin),
// in the layout Autoware's point cloud map loader reads: one PCD (binary, x y z intensity) or LAS 1.4 file per tile
// named by its origin, `pointcloud_map_metadata.yaml` (x/y resolution, each file's tile origin) and
// `map_projector_info.yaml` (Autoware's LocalCartesian projector at the map origin: the map frame; without an
// origin, `Local`). A tile holds the points of [x0, x0 + size) × [y0, y0 + size) within the box, cropped as the
// region query crops, so the tiles together are the region query's points. Tile by tile: a tile's keyframes are
// read for it (each keyframe once per tile it reaches), so memory stays a tile's. `format`: "pcd" or "las".
TileExportReport export_tiles(const MapStore& store, MapId map, const BBox& box, double size,
                              std::optional<SessionId> session, const std::string& format,
                              const std::filesystem::path& dir);

}  // namespace artslam::storage
