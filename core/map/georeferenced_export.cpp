#include "core/map/georeferenced_export.hpp"

#include "core/geo/crs_wkt.hpp"
#include "core/io/las_writer.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "artslam/version.hpp"
#include "core/geo/crs_json.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/ply_double.hpp"

namespace artslam {

namespace {

std::filesystem::path sidecar_of(const std::filesystem::path& file) { return file.string() + ".json"; }

std::string origin_text(const GeoPoint& o) {
  std::ostringstream s;
  s.precision(12);
  s << o.latitude << ' ' << o.longitude << ' ' << o.altitude;
  return s.str();
}

}  // namespace

CrsCloud convert_map_cloud(const MapCloud& enu, const CrsTransform& transform) {
  CrsCloud out{transform.crs(), transform.frame().origin(), {}};
  out.cloud.intensity = enu.intensity;
  out.cloud.points.resize(enu.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, enu.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) out.cloud.points[i] = transform.from_enu(enu.points[i]);
  });
  return out;
}

Eigen::Vector3d export_offset(const MapCloud& cloud, double step) {
  if (cloud.empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = cloud.points.front(), hi = lo;
  for (const auto& p : cloud.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  return (centre / step).array().round().matrix() * step;
}

ExportedCloud write_georeferenced_pcd(const std::filesystem::path& file, const CrsCloud& in) {
  ExportedCloud out{file, sidecar_of(file), in.cloud.size(), Eigen::Vector3d::Zero(), 0.0};
  if (in.crs.kind != CrsKind::kEnu) out.offset = export_offset(in.cloud);
  PointCloud stored;
  stored.points.resize(in.cloud.size());
  stored.intensity = in.cloud.has_intensity() ? in.cloud.intensity : std::vector<float>(in.cloud.size(), 0.f);
  for (std::size_t i = 0; i < in.cloud.size(); ++i) {
    const Eigen::Vector3d relative = in.cloud.points[i] - out.offset;
    stored.points[i] = relative.cast<float>();
    out.max_rounding_m = std::max(out.max_rounding_m, (stored.points[i].cast<double>() - relative).cwiseAbs().maxCoeff());
  }
  write_pcd(file, stored, PcdEncoding::kBinaryCompressed);

  const nlohmann::json sidecar = {
      {"description", "ART-SLAM map export: the PCD's coordinates are relative to `offset`; absolute = stored + offset"},
      {"cloud", file.filename().string()},
      {"points", out.points},
      {"fields", {"x", "y", "z", "intensity"}},
      {"field_type", "float32"},
      {"crs", crs_json(in.crs)},
      {"units", "m"},
      {"heights", "ellipsoidal: metres above the WGS84 ellipsoid (no geoid)"},
      {"offset", {out.offset.x(), out.offset.y(), out.offset.z()}},
      {"absolute", "x_abs = x + offset[0], y_abs = y + offset[1], z_abs = z + offset[2]"},
      {"max_rounding_m", out.max_rounding_m},
      {"map_origin", origin_json(in.origin)},
      {"generator", std::string("ART-SLAM map server ") + kVersion + " (" + kGitRevision + ")"}};
  std::ofstream json(out.sidecar);
  json << sidecar.dump(2) << '\n';
  if (!json) throw IoError(out.sidecar, "cannot write the sidecar");
  return out;
}

ExportedCloud write_georeferenced_ply(const std::filesystem::path& file, const CrsCloud& in) {
  const std::string epsg = in.crs.epsg ? " (EPSG:" + std::to_string(in.crs.epsg) + ")" : "";
  write_ply_double(file, in.cloud,
                   {"ART-SLAM map export, absolute coordinates in metres",
                    "crs " + std::string(to_string(in.crs.kind)) + ": " + in.crs.name + epsg + ", axes " + in.crs.axes,
                    "heights ellipsoidal (WGS84, no geoid)",
                    "map_origin lat lon height " + origin_text(in.origin) + " (" + kDatum + ")"});
  return {file, {}, in.cloud.size(), Eigen::Vector3d::Zero(), 0.0};
}

ExportedCloud write_georeferenced_las(const std::filesystem::path& file, const CrsCloud& in, bool on_the_earth) {
  LasOptions o;
  o.offset = export_offset(in.cloud);
  if (on_the_earth) o.wkt = crs_wkt(in.crs, in.origin);
  LasWriter w(file, o);
  for (std::size_t i = 0; i < in.cloud.size(); ++i) {
    LasPoint p;
    p.position = in.cloud.points[i];
    if (in.cloud.has_intensity()) p.intensity = in.cloud.intensity[i];
    w.add(p);
  }
  w.close();
  return {file, {}, in.cloud.size(), o.offset, w.max_rounding()};
}

CrsCloud read_georeferenced_pcd(const std::filesystem::path& file) {
  const auto sidecar_file = sidecar_of(file);
  std::ifstream in(sidecar_file);
  if (!in) throw IoError(sidecar_file, "no sidecar beside " + file.filename().string());
  CrsCloud out;
  Eigen::Vector3d offset;
  try {
    const auto j = nlohmann::json::parse(in);
    out.crs = crs_from_json(j.at("crs"), "crs");
    out.origin = origin_from_json(j.at("map_origin"), "map_origin");
    const auto& o = j.at("offset");
    if (!o.is_array() || o.size() != 3) throw std::invalid_argument("field 'offset' must be an array of 3 numbers");
    for (int k = 0; k < 3; ++k) offset[k] = o.at(static_cast<std::size_t>(k)).get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw IoError(sidecar_file, std::string("bad sidecar: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw IoError(sidecar_file, e.what());
  }
  const auto stored = read_pcd(file);
  out.cloud.points.reserve(stored->size());
  for (const auto& p : stored->points) out.cloud.points.push_back(p.cast<double>() + offset);
  out.cloud.intensity = stored->intensity;
  return out;
}

}  // namespace artslam
