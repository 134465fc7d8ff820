#include "storage/las_export.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/geo/crs_wkt.hpp"
#include "core/geo/local_crs.hpp"
#include "core/io/las_writer.hpp"

namespace artslam::storage {

LasExportReport export_las(const MapStore& store, MapId map, const BBox& box, CrsKind crs,
                           std::optional<SessionId> session, const std::filesystem::path& file) {
  const auto begin = std::chrono::steady_clock::now();
  const MapInfo info = store.get_map(map);
  if (!info.origin && crs != CrsKind::kEnu)
    throw StoreError("map '" + info.name + "' has no origin on the Earth (no GPS yet): only an ENU export",
                     StoreErrc::kConflict);
  const GeoPoint origin = info.origin.value_or(GeoPoint{});
  const CrsTransform transform(EnuFrame(origin), crs);
  const auto keyframes = store.keyframes_in_box(map, box, session);

  // The offset: the middle of what is exported (the keyframes' bounds within the box), in the CRS, rounded.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& k : keyframes) lo = lo.cwiseMin(k.bounds.min), hi = hi.cwiseMax(k.bounds.max);
  LasOptions options;
  if (!keyframes.empty()) {
    const Eigen::Vector3d centre = (lo.cwiseMax(box.min) + hi.cwiseMin(box.max)) / 2;
    options.offset = (transform.from_enu(centre) / 100.0).array().round() * 100.0;
  }
  if (info.origin) options.wkt = crs_wkt(transform.crs(), origin);
  LasWriter writer(file, options);

  LasExportReport report;
  std::vector<LasPoint> points;
  for (const KeyframeSummary& k : keyframes) {
    const auto record = store.get_keyframe(k.session_id, k.id);
    if (!record || !record->keyframe->cloud) continue;
    const PointCloud& cloud = *record->keyframe->cloud;
    ++report.keyframes;
    // Each point into the map frame and the CRS (in parallel), then the ones in the box written in the cloud's order.
    points.assign(cloud.size(), LasPoint{});
    std::vector<char> inside(cloud.size(), 0);
    const Eigen::Isometry3d pose = record->optimized;
    const auto source = static_cast<std::uint16_t>(std::clamp<SessionId>(k.session_id, 0, 65535));
    // UTM point by point through geodetic coordinates costs ~1 µs; its expansion around the keyframe is exact
    // to micrometres over a keyframe's reach (core/geo/local_crs.hpp).
    const LocalCrs local(transform, pose.translation());
    tbb::parallel_for(std::size_t{0}, cloud.size(), [&](std::size_t i) {
      const Eigen::Vector3d p = pose * cloud.points[i].cast<double>();
      if (!box.contains(p)) return;
      inside[i] = 1;
      LasPoint& out = points[i];
      out.position = local.from_enu(p);
      out.intensity = cloud.has_intensity() ? cloud.intensity[i] : 0.f;
      out.gps_time = k.stamp;
      out.point_source_id = source;
    });
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (inside[i]) writer.add(points[i]);
  }
  writer.close();
  report.points = writer.points();
  report.offset = options.offset;
  report.max_rounding_m = writer.max_rounding();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return report;
}

}  // namespace artslam::storage
