#pragma once
#include <filesystem>
#include <optional>

#include "core/geo/crs.hpp"
#include "storage/map_store.hpp"

namespace artslam::storage {

struct LasExportReport {
  std::size_t keyframes = 0, points = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double max_rounding_m = 0;
  double seconds = 0;
};

// A map (or one session of it) in a box as LAS 1.4 (core/io/las_writer.hpp) in `crs`, streamed from the store one
// keyframe at a time — a whole map is never held: each keyframe's cloud under its optimised pose, cropped to the
// box as the region query crops it (MapStore::points_in_box, no voxel merge), converted to the CRS in parallel and
// written. Each point carries its session as the point source id and its keyframe's scan stamp as the GPS time.
// The offset is the box of the keyframes' bounds, centred and rounded to 100 m, in the CRS. A map with no origin
// is written in its own frame without a CRS (`crs` must then be ENU: kConflict otherwise).
LasExportReport export_las(const MapStore& store, MapId map, const BBox& box, CrsKind crs,
                           std::optional<SessionId> session, const std::filesystem::path& file);

}  // namespace artslam::storage
