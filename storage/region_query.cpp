#include "storage/region_query.hpp"

#include <string>

#include "core/map/voxel_map.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/keyframe_repository.hpp"

namespace artslam::storage {

MapExtent select_map_extent(SqlConnection& db, MapId map) {
  const bool sqlite = db.dialect() == SqlDialect::kSqlite;
  auto q = db.cached(sqlite ? "SELECT count(*), min(min_x), min(min_y), min(min_z), max(max_x), max(max_y), max(max_z) "
                              "FROM keyframe_bounds WHERE min_map <= ?1 AND max_map >= ?1"
                            : "SELECT count(*), min(min_x), min(min_y), min(min_z), max(max_x), max(max_y), max(max_z) "
                              "FROM keyframe_bounds WHERE map_id = ?1");
  if (sqlite) q->bind(1, static_cast<double>(map));
  else q->bind(1, map);
  MapExtent extent;
  if (!q->step()) return extent;
  extent.keyframes = static_cast<std::size_t>(q->column_int(0));
  if (extent.keyframes == 0 || q->column_is_null(1)) return extent;
  BBox b;
  for (int a = 0; a < 3; ++a) b.min[a] = q->column_double(1 + a), b.max[a] = q->column_double(4 + a);
  extent.bounds = b;
  return extent;
}

std::vector<BoxHit> select_keyframes_in_box(SqlConnection& db, MapId map, const BBox& box, std::optional<SessionId> session) {
  validate(box);
  // Both indexes answer with boxes rounded outward to floats; the exact test on doubles follows.
  static const std::string sqlite_sql =
      "SELECT " + std::string(kSummaryColumns) +
      ", b.kf FROM keyframe_bounds b JOIN keyframes k ON k.kf = b.kf "
      "WHERE b.min_map <= ?1 AND b.max_map >= ?1 AND b.max_x >= ?2 AND b.min_x <= ?3 AND b.max_y >= ?4 "
      "AND b.min_y <= ?5 AND b.max_z >= ?6 AND b.min_z <= ?7 AND (CAST(?8 AS BIGINT) IS NULL OR k.session_id = ?8) "
      "ORDER BY k.session_id, k.keyframe_id";
  // &&& is the n-D box overlap the GiST index (gist_geometry_ops_nd) answers; M carries the map id as the
  // R*Tree's first dimension does.
  static const std::string postgres_sql =
      "SELECT " + std::string(kSummaryColumns) +
      ", b.kf FROM keyframe_bounds b JOIN keyframes k ON k.kf = b.kf "
      "WHERE b.box &&& ST_MakeLine(ST_MakePoint(?2, ?4, ?6, ?9), ST_MakePoint(?3, ?5, ?7, ?9)) "
      "AND b.map_id = ?1 AND (CAST(?8 AS BIGINT) IS NULL OR k.session_id = ?8) "
      "ORDER BY k.session_id, k.keyframe_id";
  const bool sqlite = db.dialect() == SqlDialect::kSqlite;
  auto q = db.cached(sqlite ? sqlite_sql : postgres_sql);
  if (sqlite) q->bind(1, static_cast<double>(map));
  else q->bind(1, map).bind(9, static_cast<double>(map));
  for (int a = 0; a < 3; ++a) q->bind(2 + 2 * a, box.min[a]).bind(3 + 2 * a, box.max[a]);
  if (session) q->bind(8, *session);
  std::vector<BoxHit> hits;
  while (q->step()) {
    BoxHit h{read_summary(*q, 0), q->column_int(15)};
    if (h.summary.bounds.intersects(box)) hits.push_back(std::move(h));  // exact, on doubles
  }
  return hits;
}

RegionPoints read_points(SqlConnection& db, const std::vector<BoxHit>& hits, const BBox& box,
                         const std::function<bool(const Eigen::Vector3d&)>& inside, double voxel) {
  RegionPoints out;
  std::optional<VoxelMap> voxels;
  if (voxel > 0) voxels.emplace(voxel);
  for (const BoxHit& h : hits) {
    PointCloud cloud;
    {
      auto q = db.cached("SELECT cloud FROM keyframe_data WHERE kf = ?");
      q->bind(1, h.kf);
      if (!q->step()) continue;  // not in this snapshot
      const std::string what = "keyframe " + std::to_string(h.summary.id) + " of session " +
                               std::to_string(h.summary.session_id) + " cloud";
      cloud = decode_cloud(q->column_blob_view(0), what.c_str());
    }
    ++out.keyframes;
    out.points_read += cloud.size();
    const Eigen::Isometry3d& pose = h.summary.optimized;
    // Kept points stay in the sensor frame for the voxel map (it moves them itself, in double).
    PointCloud kept;
    PointCloud& target = voxels ? kept : out.cloud;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d p = pose * cloud.points[i].cast<double>();
      if (!box.contains(p) || (inside && !inside(p))) continue;
      target.points.push_back(voxels ? cloud.points[i] : p.cast<float>());
      if (cloud.has_intensity()) target.intensity.push_back(cloud.intensity[i]);
    }
    if (voxels) voxels->add(kept, pose);
  }
  if (voxels) out.cloud = std::move(*voxels->cloud());
  // One intensity per point or none: clouds without intensity would leave the array short.
  if (out.cloud.intensity.size() != out.cloud.points.size()) out.cloud.intensity.clear();
  return out;
}

}  // namespace artslam::storage
