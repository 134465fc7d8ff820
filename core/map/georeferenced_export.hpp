#pragma once
#include <Eigen/Core>
#include <filesystem>

#include "core/geo/crs.hpp"
#include "core/types/map_cloud.hpp"

namespace artslam {

// A map cloud in one CRS: absolute coordinates in double, and the map origin for the metadata.
struct CrsCloud {
  Crs crs;
  GeoPoint origin;
  MapCloud cloud;
};

// Converts map-frame (ENU) points to transform.crs() (in parallel).
CrsCloud convert_map_cloud(const MapCloud& enu, const CrsTransform& transform);

// The offset a georeferenced PCD stores its float32 coordinates against: the centre of the cloud's bounding
// box rounded to `step` metres (a round number a person can type; the centre, not the centroid, because
// the largest stored magnitude is what float32 rounding grows with). Zero for an empty cloud.
Eigen::Vector3d export_offset(const MapCloud& cloud, double step = 100.0);

struct ExportedCloud {
  std::filesystem::path file;
  std::filesystem::path sidecar;  // PCD only: `file` + ".json"
  std::size_t points = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double max_rounding_m = 0;  // PCD only: the largest change of a coordinate by its float32 storage
};

// PCD (binary_compressed, float32 x y z intensity; PCL and CloudCompare read it) holding coordinates relative
// to an offset: export_offset() for UTM and ECEF, zero for ENU. Beside it, `<file>.json` (the sidecar) gives
// the CRS, the offset, the units and the map origin: absolute = stored + offset. Within 8 km of the offset,
// float32 keeps every coordinate to 0.5 mm (max_rounding_m reports the actual figure).
ExportedCloud write_georeferenced_pcd(const std::filesystem::path& file, const CrsCloud& cloud);

// PLY with absolute double coordinates (core/io/ply_double.hpp) and the CRS and origin as header comments.
ExportedCloud write_georeferenced_ply(const std::filesystem::path& file, const CrsCloud& cloud);

// LAS 1.4, point format 6 (core/io/las_writer.hpp): integer coordinates at 1 mm around export_offset() (every
// coordinate within 0.5 mm; max_rounding_m reports it), intensity, the CRS as an OGC WKT VLR (core/geo/crs_wkt.hpp);
// `on_the_earth` false (a map frame no GPS anchored): no CRS, the coordinates the map frame's.
ExportedCloud write_georeferenced_las(const std::filesystem::path& file, const CrsCloud& cloud, bool on_the_earth = true);

// Reads a PCD written by write_georeferenced_pcd back to absolute coordinates (stored + offset, in double)
// through its sidecar. Throws IoError naming the PCD or the sidecar and what is wrong.
CrsCloud read_georeferenced_pcd(const std::filesystem::path& file);

}  // namespace artslam
