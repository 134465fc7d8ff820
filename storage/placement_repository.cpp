#include "storage/placement_repository.hpp"

#include "storage/blob_codec.hpp"
#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

bool foreign_key_failure(const StoreError& e) {
  const std::string what = e.what();  // SQLite's words, PostgreSQL's
  return what.find("FOREIGN KEY") != std::string::npos || what.find("foreign key") != std::string::npos;
}

std::optional<std::uint64_t> optional_id(const SqlStatement& q, int column) {
  if (q.column_is_null(column)) return std::nullopt;
  return static_cast<std::uint64_t>(q.column_int(column));
}
std::optional<double> optional_double(const SqlStatement& q, int column) {
  if (q.column_is_null(column)) return std::nullopt;
  return q.column_double(column);
}

}  // namespace

void insert_priors(SqlConnection& db, SessionId session, std::span<const SessionId> priors) {
  for (const SessionId prior : priors) {
    if (prior == session) throw StoreError("a session cannot be its own prior", StoreErrc::kInvalid);
    auto q = db.cached("INSERT INTO session_priors (session_id, prior_session_id) VALUES (?, ?) ON CONFLICT DO NOTHING");
    q->bind(1, session).bind(2, prior);
    try {
      q->run();
    } catch (const StoreError& e) {
      if (foreign_key_failure(e))
        throw StoreError("prior session " + std::to_string(prior) + " of session " + std::to_string(session) +
                             " does not exist",
                         StoreErrc::kNotFound);
      throw;
    }
  }
}

std::vector<SessionId> select_priors(SqlConnection& db, SessionId session) {
  auto q = db.cached("SELECT prior_session_id FROM session_priors WHERE session_id = ? ORDER BY prior_session_id");
  q->bind(1, session);
  std::vector<SessionId> out;
  while (q->step()) out.push_back(q->column_int(0));
  return out;
}

void upsert_placement(SqlConnection& db, SessionId session, const PlacementRecord& p) {
  const bool lidar = p.method == PlacementMethod::kLidar;
  if (lidar != (p.keyframe_id && p.map_session && p.map_keyframe_id))
    throw StoreError("session " + std::to_string(session) +
                         ": a lidar placement names its keyframe and the map keyframe, no other does",
                     StoreErrc::kInvalid);
  auto q = db.cached(
      "INSERT INTO session_placements (session_id, method, keyframe_id, confirmed_keyframe_id, map_session_id, "
      "map_keyframe_id, fitness, overlap, scan_context_distance, searches, placed_at) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id) DO UPDATE SET method = excluded.method, "
      "keyframe_id = excluded.keyframe_id, confirmed_keyframe_id = excluded.confirmed_keyframe_id, "
      "map_session_id = excluded.map_session_id, map_keyframe_id = excluded.map_keyframe_id, "
      "fitness = excluded.fitness, overlap = excluded.overlap, scan_context_distance = excluded.scan_context_distance, "
      "searches = excluded.searches, placed_at = excluded.placed_at");
  q->bind(1, session).bind(2, to_string(p.method));
  if (p.keyframe_id) q->bind(3, static_cast<std::int64_t>(*p.keyframe_id));
  if (p.confirmed_keyframe_id) q->bind(4, static_cast<std::int64_t>(*p.confirmed_keyframe_id));
  if (p.map_session) q->bind(5, *p.map_session);
  if (p.map_keyframe_id) q->bind(6, static_cast<std::int64_t>(*p.map_keyframe_id));
  if (p.fitness) q->bind(7, *p.fitness);
  if (p.overlap) q->bind(8, *p.overlap);
  if (p.scan_context_distance) q->bind(9, *p.scan_context_distance);
  if (p.searches) q->bind(10, static_cast<std::int64_t>(*p.searches));
  q->bind(11, unix_now());
  q->run();
}

std::optional<PlacementRecord> select_placement(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "SELECT method, keyframe_id, confirmed_keyframe_id, map_session_id, map_keyframe_id, fitness, overlap, "
      "scan_context_distance, searches, placed_at FROM session_placements WHERE session_id = ?");
  q->bind(1, session);
  if (!q->step()) return std::nullopt;
  PlacementRecord p;
  p.method = parse_placement_method(q->column_text(0));
  p.keyframe_id = optional_id(*q, 1);
  p.confirmed_keyframe_id = optional_id(*q, 2);
  if (!q->column_is_null(3)) p.map_session = q->column_int(3);
  p.map_keyframe_id = optional_id(*q, 4);
  p.fitness = optional_double(*q, 5);
  p.overlap = optional_double(*q, 6);
  p.scan_context_distance = optional_double(*q, 7);
  p.searches = optional_id(*q, 8);
  p.placed_at = q->column_double(9);
  return p;
}

std::vector<SessionId> select_placed_done_sessions(SqlConnection& db, MapId map, SessionId except) {
  auto q = db.cached(
      "SELECT s.id FROM sessions s JOIN session_placements p ON p.session_id = s.id "
      "WHERE s.map_id = ? AND s.state = 'done' AND s.localize = 0 AND s.id <> ? ORDER BY s.id");
  q->bind(1, map).bind(2, except);
  std::vector<SessionId> out;
  while (q->step()) out.push_back(q->column_int(0));
  return out;
}

bool map_has_placed_session(SqlConnection& db, MapId map) {
  auto q = db.cached(
      "SELECT count(*) FROM sessions s JOIN session_placements p ON p.session_id = s.id WHERE s.map_id = ?");
  q->bind(1, map);
  return q->step() && q->column_int(0) > 0;
}

bool map_has_first_session(SqlConnection& db, MapId map) {
  auto q = db.cached(
      "SELECT count(*) FROM sessions s JOIN session_placements p ON p.session_id = s.id "
      "WHERE s.map_id = ? AND p.method = 'first'");
  q->bind(1, map);
  return q->step() && q->column_int(0) > 0;
}

void upsert_cross_edges(SqlConnection& db, SessionId session, std::span<const CrossSessionEdge> edges) {
  for (const CrossSessionEdge& e : edges) {
    const std::string name = "cross-session loop from session " + std::to_string(e.map_session) + " keyframe " +
                             std::to_string(e.map_keyframe_id) + " to keyframe " + std::to_string(e.keyframe_id);
    if (e.map_session == session) throw StoreError(name + ": both ends in one session", StoreErrc::kInvalid);
    if (!e.information.allFinite() || !e.relative.matrix().allFinite())
      throw StoreError(name + ": not finite", StoreErrc::kInvalid);
    auto q = db.cached(
        "INSERT INTO cross_session_edges (session_id, keyframe_id, map_session_id, map_keyframe_id, measurement, "
        "information, fitness) VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id, keyframe_id, map_session_id, "
        "map_keyframe_id) DO UPDATE SET measurement = excluded.measurement, information = excluded.information, "
        "fitness = excluded.fitness");
    q->bind(1, session).bind(2, static_cast<std::int64_t>(e.keyframe_id)).bind(3, e.map_session);
    q->bind(4, static_cast<std::int64_t>(e.map_keyframe_id));
    q->bind_blob(5, pose_blob(e.relative)).bind_blob(6, matrix_blob(e.information));
    if (e.fitness) q->bind(7, *e.fitness);
    try {
      q->run();
    } catch (const StoreError& err) {
      if (foreign_key_failure(err)) throw StoreError(name + ": an endpoint is not a stored keyframe", StoreErrc::kNotFound);
      throw;
    }
  }
}

std::vector<CrossSessionEdge> select_cross_edges(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "SELECT keyframe_id, map_session_id, map_keyframe_id, measurement, information, fitness FROM cross_session_edges "
      "WHERE session_id = ? ORDER BY keyframe_id, map_session_id, map_keyframe_id");
  q->bind(1, session);
  std::vector<CrossSessionEdge> out;
  while (q->step()) {
    CrossSessionEdge e;
    e.keyframe_id = static_cast<std::uint64_t>(q->column_int(0));
    e.map_session = q->column_int(1);
    e.map_keyframe_id = static_cast<std::uint64_t>(q->column_int(2));
    e.relative = pose_from_blob(q->column_blob_view(3), "cross-session edge measurement");
    const Eigen::MatrixXd info = matrix_from_blob(q->column_blob_view(4), "cross-session edge information");
    if (info.rows() != 6 || info.cols() != 6) throw StoreError("cross-session edge information is not 6×6", StoreErrc::kBadFile);
    e.information = info;
    e.fitness = optional_double(*q, 5);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<CrossSessionLoop> select_cross_loops(SqlConnection& db, MapId map, std::optional<SessionId> session) {
  auto q = db.cached(
      "SELECT e.session_id, e.keyframe_id, e.map_session_id, e.map_keyframe_id, e.fitness, a.scan_seq, a.optimized, "
      "b.scan_seq, b.optimized FROM sessions s JOIN cross_session_edges e ON e.session_id = s.id "
      "JOIN keyframes a ON a.session_id = e.session_id AND a.keyframe_id = e.keyframe_id "
      "JOIN keyframes b ON b.session_id = e.map_session_id AND b.keyframe_id = e.map_keyframe_id "
      "WHERE s.map_id = ?1 AND (CAST(?2 AS BIGINT) IS NULL OR s.id = ?2) "
      "ORDER BY e.session_id, e.keyframe_id, e.map_session_id, e.map_keyframe_id");
  q->bind(1, map);
  if (session) q->bind(2, *session);
  std::vector<CrossSessionLoop> out;
  while (q->step()) {
    CrossSessionLoop l;
    l.session = q->column_int(0);
    l.keyframe_id = static_cast<std::uint64_t>(q->column_int(1));
    l.map_session = q->column_int(2);
    l.map_keyframe_id = static_cast<std::uint64_t>(q->column_int(3));
    l.fitness = optional_double(*q, 4);
    l.scan = static_cast<std::uint64_t>(q->column_int(5));
    l.position = pose_from_blob(q->column_blob_view(6), "keyframe pose").translation();
    l.map_scan = static_cast<std::uint64_t>(q->column_int(7));
    l.map_position = pose_from_blob(q->column_blob_view(8), "keyframe pose").translation();
    out.push_back(l);
  }
  return out;
}

void clear_placement(SqlConnection& db, SessionId session) {
  for (const char* sql : {"DELETE FROM cross_session_edges WHERE session_id = ?",
                          "DELETE FROM session_placements WHERE session_id = ?",
                          "DELETE FROM session_priors WHERE session_id = ?"}) {
    auto q = db.cached(sql);
    q->bind(1, session);
    q->run();
  }
}

}  // namespace artslam::storage
