#include "storage/keyframe_repository.hpp"

#include <string>

#include "core/util/geometry.hpp"

namespace artslam::storage {

namespace {

std::string keyframe_name(SessionId session, std::uint64_t id) {
  return "keyframe " + std::to_string(id) + " of session " + std::to_string(session);
}

// The spatial index row of a keyframe: SQLite's R*Tree (the map id a degenerate first dimension), or
// PostgreSQL's table whose PostGIS box (generated from these columns) has a GiST index (pg_schema.cpp).
void write_bounds(SqlConnection& db, std::int64_t kf, MapId map, const BBox& b) {
  if (db.dialect() == SqlDialect::kSqlite) {
    auto q = db.cached("INSERT OR REPLACE INTO keyframe_bounds VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    const double m = static_cast<double>(map);
    q->bind(1, kf).bind(2, m).bind(3, m);
    q->bind(4, b.min.x()).bind(5, b.max.x()).bind(6, b.min.y()).bind(7, b.max.y()).bind(8, b.min.z()).bind(9, b.max.z());
    q->run();
    return;
  }
  auto q = db.cached(
      "INSERT INTO keyframe_bounds (kf, map_id, min_x, max_x, min_y, max_y, min_z, max_z) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (kf) DO UPDATE SET map_id = excluded.map_id, "
      "min_x = excluded.min_x, max_x = excluded.max_x, min_y = excluded.min_y, max_y = excluded.max_y, "
      "min_z = excluded.min_z, max_z = excluded.max_z");
  q->bind(1, kf).bind(2, map);
  q->bind(3, b.min.x()).bind(4, b.max.x()).bind(5, b.min.y()).bind(6, b.max.y()).bind(7, b.min.z()).bind(8, b.max.z());
  q->run();
}

KeyframeRecord read_record(SqlStatement& q, SessionId session) {
  // Columns: summary (0..14), cloud (15), scan_context (16), imu (17), odom_information (18).
  const KeyframeSummary s = read_summary(q, 0);
  const std::string what = keyframe_name(session, s.id);
  auto kf = std::make_shared<Keyframe>();
  kf->id = s.id;
  kf->scan_seq = s.scan_seq;
  kf->stamp = s.stamp;
  kf->accum_distance = s.accum_distance;
  kf->odom = s.odom;
  kf->cloud = std::make_shared<const PointCloud>(decode_cloud(q.column_blob_view(15), (what + " cloud").c_str()));
  if (s.floor) kf->floor = FloorCoeffs{s.stamp, s.scan_seq, *s.floor};
  if (!q.column_is_null(17)) kf->imu = imu_from_blob(q.column_blob_view(17), (what + " imu").c_str());
  if (!q.column_is_null(18)) {
    const Eigen::MatrixXd m = matrix_from_blob(q.column_blob_view(18), (what + " odometry information").c_str());
    if (m.rows() != 6 || m.cols() != 6 || !m.allFinite())
      throw StoreError(what + " odometry information is not a finite 6×6 matrix", StoreErrc::kBadFile);
    kf->odom_information = Matrix6d(m);
  }
  KeyframeRecord r;
  r.keyframe = kf;
  r.optimized = s.optimized;
  if (!q.column_is_null(16))
    r.scan_context =
        std::make_shared<const ScanContext>(scan_context_from_blob(q.column_blob_view(16), (what + " scan context").c_str()));
  return r;
}

const std::string& record_query(bool one) {
  static const std::string base = "SELECT " + std::string(kSummaryColumns) +
                                  ", d.cloud, d.scan_context, k.imu, k.odom_information FROM keyframes k "
                                  "JOIN keyframe_data d ON d.kf = k.kf "
                                  "WHERE k.session_id = ?1 ";
  static const std::string single = base + "AND k.keyframe_id = ?2", all = base + "ORDER BY k.keyframe_id";
  return one ? single : all;
}

}  // namespace

KeyframeSummary read_summary(SqlStatement& q, int c) {
  KeyframeSummary s;
  s.session_id = q.column_int(c);
  s.id = static_cast<std::uint64_t>(q.column_int(c + 1));
  s.scan_seq = static_cast<std::uint64_t>(q.column_int(c + 2));
  s.stamp = q.column_double(c + 3);
  s.accum_distance = q.column_double(c + 4);
  const std::string what = keyframe_name(s.session_id, s.id);
  s.odom = pose_from_blob(q.column_blob_view(c + 5), (what + " odometry pose").c_str());
  s.optimized = pose_from_blob(q.column_blob_view(c + 6), (what + " optimised pose").c_str());
  if (!q.column_is_null(c + 7)) {
    const auto f = doubles_from_blob(q.column_blob_view(c + 7), (what + " floor").c_str());
    if (f.size() != 4) throw StoreError(what + " floor is not 4 coefficients", StoreErrc::kBadFile);
    s.floor = Eigen::Vector4d(f[0], f[1], f[2], f[3]);
  }
  s.points = static_cast<std::size_t>(q.column_int(c + 8));
  for (int a = 0; a < 3; ++a) {
    s.local_bounds.min[a] = q.column_double(c + 9 + a);
    s.local_bounds.max[a] = q.column_double(c + 12 + a);
  }
  s.bounds = transformed_bounds(s.local_bounds, s.optimized);
  return s;
}

EncodedKeyframe encode_keyframe(const KeyframeRecord& record, const CloudCodecOptions& options) {
  if (!record.keyframe) throw StoreError("a keyframe record without its keyframe", StoreErrc::kInvalid);
  const Keyframe& k = *record.keyframe;
  if (!is_finite(k.odom) || !is_finite(record.optimized))
    throw StoreError("keyframe " + std::to_string(k.id) + ": its pose is not finite", StoreErrc::kInvalid);
  static const PointCloud kEmpty;
  const PointCloud& cloud = k.cloud ? *k.cloud : kEmpty;
  EncodedKeyframe e;
  e.id = k.id;
  e.scan_seq = k.scan_seq;
  e.stamp = k.stamp;
  e.accum_distance = k.accum_distance;
  e.odom = pose_blob(k.odom);
  e.optimized = pose_blob(record.optimized);
  e.optimized_pose = record.optimized;
  e.cloud = encode_cloud(cloud, options);
  e.points = cloud.size();
  // Bounds of what is stored: decoded points may lie half a quantum beyond the original ones. An empty
  // cloud is indexed as the pose's point.
  if (cloud.empty()) {
    e.local_bounds = BBox{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  } else {
    const double half = 0.5 * cloud_blob_info(e.cloud).quantum;
    e.local_bounds = cloud_bounds(cloud);
    e.local_bounds.min.array() -= half;
    e.local_bounds.max.array() += half;
  }
  if (k.floor) e.floor = doubles_blob(std::span<const double>(k.floor->coeffs.data(), 4));
  if (k.imu) e.imu = imu_blob(*k.imu);
  if (k.odom_information) e.odom_information = matrix_blob(*k.odom_information);
  if (record.scan_context) e.scan_context = scan_context_blob(*record.scan_context);
  return e;
}

void upsert_keyframes(SqlConnection& db, const SessionHead& session, std::span<const EncodedKeyframe> keyframes) {
  for (const EncodedKeyframe& e : keyframes) {
    std::int64_t kf = 0;
    {
      auto q = db.cached(
          "INSERT INTO keyframes (session_id, keyframe_id, scan_seq, stamp, accum_distance, odom, optimized, floor, imu, "
          "points, min_x, min_y, min_z, max_x, max_y, max_z, odom_information) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
          "ON CONFLICT (session_id, keyframe_id) DO UPDATE SET scan_seq = excluded.scan_seq, stamp = excluded.stamp, "
          "accum_distance = excluded.accum_distance, odom = excluded.odom, optimized = excluded.optimized, "
          "floor = excluded.floor, imu = excluded.imu, points = excluded.points, min_x = excluded.min_x, "
          "min_y = excluded.min_y, min_z = excluded.min_z, max_x = excluded.max_x, max_y = excluded.max_y, "
          "max_z = excluded.max_z, odom_information = excluded.odom_information RETURNING kf");
      q->bind(1, session.id).bind(2, static_cast<std::int64_t>(e.id)).bind(3, static_cast<std::int64_t>(e.scan_seq));
      q->bind(4, e.stamp).bind(5, e.accum_distance).bind_blob(6, e.odom).bind_blob(7, e.optimized);
      if (e.floor) q->bind_blob(8, *e.floor);
      if (e.imu) q->bind_blob(9, *e.imu);
      q->bind(10, static_cast<std::int64_t>(e.points));
      for (int a = 0; a < 3; ++a) q->bind(11 + a, e.local_bounds.min[a]).bind(14 + a, e.local_bounds.max[a]);
      if (e.odom_information) q->bind_blob(17, *e.odom_information);
      if (!q->step()) throw StoreError("inserting " + keyframe_name(session.id, e.id) + " returned no row");
      kf = q->column_int(0);
    }
    {
      auto q = db.cached(
          "INSERT INTO keyframe_data (kf, cloud, scan_context) VALUES (?, ?, ?) "
          "ON CONFLICT (kf) DO UPDATE SET cloud = excluded.cloud, scan_context = excluded.scan_context");
      q->bind(1, kf).bind_blob(2, e.cloud);
      if (e.scan_context) q->bind_blob(3, *e.scan_context);
      q->run();
    }
    // A localisation-only session's keyframes are not part of the map: no row in its spatial index.
    if (!session.localize) write_bounds(db, kf, session.map_id, transformed_bounds(e.local_bounds, e.optimized_pose));
  }
}

void update_optimized(SqlConnection& db, const SessionHead& session, std::span<const KeyframePose> poses) {
  for (const KeyframePose& p : poses) {
    if (!is_finite(p.pose))
      throw StoreError(keyframe_name(session.id, p.id) + ": optimised pose is not finite", StoreErrc::kInvalid);
    auto q = db.cached(
        "UPDATE keyframes SET optimized = ? WHERE session_id = ? AND keyframe_id = ? "
        "RETURNING kf, min_x, min_y, min_z, max_x, max_y, max_z");
    q->bind_blob(1, pose_blob(p.pose)).bind(2, session.id).bind(3, static_cast<std::int64_t>(p.id));
    if (!q->step()) throw StoreError("no " + keyframe_name(session.id, p.id), StoreErrc::kNotFound);
    const std::int64_t kf = q->column_int(0);
    BBox local;
    for (int a = 0; a < 3; ++a) local.min[a] = q->column_double(1 + a), local.max[a] = q->column_double(4 + a);
    q->run();  // RETURNING rows must be stepped to the end before the next statement
    if (!session.localize) write_bounds(db, kf, session.map_id, transformed_bounds(local, p.pose));
  }
}

std::vector<KeyframeSummary> select_keyframe_summaries(SqlConnection& db, SessionId session) {
  static const std::string sql =
      "SELECT " + std::string(kSummaryColumns) + " FROM keyframes k WHERE k.session_id = ? ORDER BY k.keyframe_id";
  auto q = db.cached(sql);
  q->bind(1, session);
  std::vector<KeyframeSummary> out;
  while (q->step()) out.push_back(read_summary(*q, 0));
  return out;
}

std::optional<KeyframeRecord> select_keyframe(SqlConnection& db, SessionId session, std::uint64_t id) {
  auto q = db.cached(record_query(true));
  q->bind(1, session).bind(2, static_cast<std::int64_t>(id));
  if (!q->step()) return std::nullopt;
  return read_record(*q, session);
}

std::vector<KeyframeRecord> select_keyframes(SqlConnection& db, SessionId session) {
  auto q = db.cached(record_query(false));
  q->bind(1, session);
  std::vector<KeyframeRecord> out;
  while (q->step()) out.push_back(read_record(*q, session));
  return out;
}

}  // namespace artslam::storage
