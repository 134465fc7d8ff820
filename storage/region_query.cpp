#include "storage/region_query.hpp"

#include <tbb/parallel_for.h>

#include <string>

#include "core/map/voxel_map.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/keyframe_repository.hpp"

namespace artslam::storage {

std::vector<BoxHit> select_keyframes_in_box(Database& db, MapId map, const BBox& box, std::optional<SessionId> session) {
  validate(box);
  static const std::string sql =
      "SELECT " + std::string(kSummaryColumns) +
      ", b.kf FROM keyframe_bounds b JOIN keyframes k ON k.kf = b.kf "
      "WHERE b.min_map <= ?1 AND b.max_map >= ?1 AND b.max_x >= ?2 AND b.min_x <= ?3 AND b.max_y >= ?4 "
      "AND b.min_y <= ?5 AND b.max_z >= ?6 AND b.min_z <= ?7 AND (?8 IS NULL OR k.session_id = ?8) "
      "ORDER BY k.session_id, k.keyframe_id";
  auto q = db.cached(sql);
  q->bind(1, static_cast<double>(map));
  for (int a = 0; a < 3; ++a) q->bind(2 + 2 * a, box.min[a]).bind(3 + 2 * a, box.max[a]);
  if (session) q->bind(8, *session);
  std::vector<BoxHit> hits;
  while (q->step()) {
    BoxHit h{read_summary(*q, 0), q->column_int(15)};
    if (h.summary.bounds.intersects(box)) hits.push_back(std::move(h));  // exact, on doubles
  }
  return hits;
}

RegionPoints read_points(Database& db, const std::vector<BoxHit>& hits, const BBox& box,
                         const std::function<bool(const Eigen::Vector3d&)>& inside, double voxel) {
  // The blobs are read on this thread (a connection is used by one thread at a time), then decoded and
  // cropped in parallel (decoding is most of the cost); the pieces are merged in keyframe order, so the
  // result does not depend on the number of threads.
  std::vector<std::vector<std::uint8_t>> blobs(hits.size());
  std::vector<char> found(hits.size(), 0);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    auto q = db.cached("SELECT cloud FROM keyframe_data WHERE kf = ?");
    q->bind(1, hits[i].kf);
    if (q->step()) blobs[i] = q->column_blob(0), found[i] = 1;
  }
  const bool to_voxels = voxel > 0;
  std::vector<PointCloud> pieces(hits.size());
  std::vector<std::size_t> read(hits.size(), 0);
  tbb::parallel_for(std::size_t{0}, hits.size(), [&](std::size_t i) {
    if (!found[i]) return;
    const KeyframeSummary& k = hits[i].summary;
    const std::string what = "keyframe " + std::to_string(k.id) + " of session " + std::to_string(k.session_id) + " cloud";
    const PointCloud cloud = decode_cloud(blobs[i], what.c_str());
    read[i] = cloud.size();
    // For the voxel map the kept points stay in the sensor frame (it moves them itself, in double).
    PointCloud& piece = pieces[i];
    for (std::size_t j = 0; j < cloud.size(); ++j) {
      const Eigen::Vector3d p = k.optimized * cloud.points[j].cast<double>();
      if (!box.contains(p) || (inside && !inside(p))) continue;
      piece.points.push_back(to_voxels ? cloud.points[j] : p.cast<float>());
      if (cloud.has_intensity()) piece.intensity.push_back(cloud.intensity[j]);
    }
  });

  RegionPoints out;
  std::optional<VoxelMap> voxels;
  if (to_voxels) voxels.emplace(voxel);
  bool intensity = true;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (!found[i]) continue;  // not in this snapshot
    ++out.keyframes;
    out.points_read += read[i];
    const PointCloud& piece = pieces[i];
    intensity = intensity && piece.intensity.size() == piece.points.size();
    if (voxels) {
      voxels->add(piece, hits[i].summary.optimized);
      continue;
    }
    out.cloud.points.insert(out.cloud.points.end(), piece.points.begin(), piece.points.end());
    out.cloud.intensity.insert(out.cloud.intensity.end(), piece.intensity.begin(), piece.intensity.end());
  }
  if (voxels) out.cloud = std::move(*voxels->cloud());
  // One intensity per point or none at all.
  if (!intensity || out.cloud.intensity.size() != out.cloud.points.size()) out.cloud.intensity.clear();
  return out;
}

}  // namespace artslam::storage
