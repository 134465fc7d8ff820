#pragma once
#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

#include "core/geo/enu_frame.hpp"

namespace artslam {

// The drive as GeoJSON (RFC 7946): a FeatureCollection with one Feature whose LineString has one vertex
// per scan, in order, [longitude, latitude, height] of the LiDAR origin (WGS84; height above the
// ellipsoid, as RFC 7946 prescribes; degrees to 1e-9, ~0.1 mm). `scan_poses` are LiDAR poses in the map
// (ENU) frame of `frame`. One scan gives a Point, none a null geometry (a LineString needs two vertices).
// Properties: frame count, datum and height reference, the map origin. Throws IoError if unwritable.
void write_trajectory_geojson(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& scan_poses,
                              const EnuFrame& frame);

// georef.json: how the map is anchored to the Earth. The map origin and datum, the map frame (ENU at the
// origin), the UTM zone/EPSG the UTM exports use (null in the polar caps) and ECEF, and T_map_first, the
// pose of the first scan's LiDAR frame in the map frame (4×4, row-major nested arrays).
void write_georef_json(const std::filesystem::path& file, const EnuFrame& frame, const Eigen::Isometry3d& T_map_first);

}  // namespace artslam
