#include "core/geo/geojson.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "artslam/version.hpp"
#include "core/geo/crs_json.hpp"
#include "core/io/io_error.hpp"

namespace artslam {

namespace {

// To `scale` = 10^digits: dividing the rounded integer by the exact power of ten gives the double nearest
// the short decimal, so the JSON shows 45.477986904, not 45.477986904000005.
double round_to(double v, double scale) { return std::round(v * scale) / scale; }

nlohmann::json position(const GeoPoint& g) {
  return {round_to(g.longitude, 1e9), round_to(g.latitude, 1e9), round_to(g.altitude, 1e4)};
}

void write_json(const std::filesystem::path& file, const nlohmann::json& j, int indent) {
  std::ofstream out(file);
  out << j.dump(indent) << '\n';
  if (!out) throw IoError(file, "cannot write");
}

}  // namespace

void write_trajectory_geojson(const std::filesystem::path& file, const std::vector<Eigen::Isometry3d>& scan_poses,
                              const EnuFrame& frame) {
  nlohmann::json coordinates = nlohmann::json::array();
  for (const auto& pose : scan_poses) coordinates.push_back(position(frame.to_geodetic(pose.translation())));
  nlohmann::json geometry = nullptr;
  if (scan_poses.size() >= 2) geometry = {{"type", "LineString"}, {"coordinates", coordinates}};
  else if (scan_poses.size() == 1) geometry = {{"type", "Point"}, {"coordinates", coordinates[0]}};
  const nlohmann::json feature = {
      {"type", "Feature"},
      {"geometry", geometry},
      {"properties",
       {{"name", "trajectory"},
        {"frames", scan_poses.size()},
        {"vertex", "LiDAR origin of each scan, in scan order"},
        {"datum", "WGS84"},
        {"height", "metres above the WGS84 ellipsoid"},
        {"map_origin", origin_json(frame.origin())},
        {"generator", std::string("ART-SLAM map server ") + kVersion}}}};
  // Compact: a long drive has tens of thousands of vertices.
  write_json(file, {{"type", "FeatureCollection"}, {"features", nlohmann::json::array({feature})}}, -1);
}

void write_georef_json(const std::filesystem::path& file, const EnuFrame& frame, const Eigen::Isometry3d& T_map_first) {
  nlohmann::json T = nlohmann::json::array();
  const Eigen::Matrix4d m = T_map_first.matrix();
  for (int r = 0; r < 4; ++r) T.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  nlohmann::json utm = nullptr;
  try {
    utm = crs_json(utm_crs(frame.origin()));
  } catch (const std::invalid_argument&) {
    // polar cap: no UTM exports
  }
  const nlohmann::json j = {
      {"map_origin", origin_json(frame.origin())},
      {"datum", kDatum},
      {"map_frame", crs_json(enu_crs())},
      {"utm", utm},
      {"ecef", crs_json(ecef_crs())},
      {"units", "m"},
      {"T_map_first", T},
      {"T_map_first_note", "pose of the first scan's LiDAR frame in the map (ENU) frame; row-major 4x4"},
      {"generator", std::string("ART-SLAM map server ") + kVersion + " (" + kGitRevision + ")"}};
  write_json(file, j, 2);
}

}  // namespace artslam
