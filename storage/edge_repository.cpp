#include "storage/edge_repository.hpp"

#include "storage/blob_codec.hpp"

namespace artslam::storage {

namespace {
#define ARTSLAM_EDGE_UPSERT(NULL_TO)                                                                             \
  "INSERT INTO edges (session_id, type, from_keyframe, to_keyframe, measurement, information, fitness) "         \
  "VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id, type, from_keyframe, " NULL_TO "(to_keyframe, -1)) "   \
  "DO UPDATE SET measurement = excluded.measurement, information = excluded.information, fitness = excluded.fitness"
constexpr std::string_view kUpsertSqlite = ARTSLAM_EDGE_UPSERT("ifnull");
constexpr std::string_view kUpsertPostgres = ARTSLAM_EDGE_UPSERT("coalesce");
#undef ARTSLAM_EDGE_UPSERT
}  // namespace

void upsert_edges(SqlConnection& db, SessionId session, std::span<const EdgeRecord> edges) {
  for (const EdgeRecord& e : edges) {
    const std::string name = std::string(to_string(e.kind)) + " edge from keyframe " + std::to_string(e.from);
    if (!storable(e.kind)) throw StoreError(name + ": not a kind the store keeps", StoreErrc::kInvalid);
    if (e.information.rows() != e.information.cols() || e.information.size() == 0)
      throw StoreError(name + ": the information matrix must be square", StoreErrc::kInvalid);
    if (!e.information.allFinite()) throw StoreError(name + ": the information is not finite", StoreErrc::kInvalid);
    // A REPLACE would delete and re-insert; the upsert keeps the row (and its id, so the order of insertion).
    // The conflict target names the unique index's expression, spelled as each schema spells it.
    auto q = db.cached(db.dialect() == SqlDialect::kSqlite ? kUpsertSqlite : kUpsertPostgres);
    q->bind(1, session).bind(2, to_string(e.kind)).bind(3, static_cast<std::int64_t>(e.from));
    if (e.to) q->bind(4, static_cast<std::int64_t>(*e.to));
    q->bind_blob(5, doubles_blob(e.measurement)).bind_blob(6, matrix_blob(e.information));
    if (e.fitness) q->bind(7, *e.fitness);
    try {
      q->run();
    } catch (const StoreError& err) {
      // The foreign keys: both endpoints must be stored keyframes of the session.
      if (std::string(err.what()).find("FOREIGN KEY") != std::string::npos ||
          std::string(err.what()).find("foreign key") != std::string::npos)  // SQLite's words, PostgreSQL's
        throw StoreError(name + (e.to ? " to " + std::to_string(*e.to) : std::string()) +
                             ": an endpoint is not a stored keyframe of session " + std::to_string(session),
                         StoreErrc::kNotFound);
      throw;
    }
  }
}

std::vector<EdgeRecord> select_edges(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "SELECT type, from_keyframe, to_keyframe, measurement, information, fitness FROM edges WHERE session_id = ? "
      "ORDER BY id");
  q->bind(1, session);
  std::vector<EdgeRecord> out;
  while (q->step()) {
    EdgeRecord e;
    e.kind = parse_edge_type(q->column_text(0));
    e.from = static_cast<std::uint64_t>(q->column_int(1));
    if (!q->column_is_null(2)) e.to = static_cast<std::uint64_t>(q->column_int(2));
    e.measurement = doubles_from_blob(q->column_blob_view(3), "edge measurement");
    e.information = matrix_from_blob(q->column_blob_view(4), "edge information");
    if (!q->column_is_null(5)) e.fitness = q->column_double(5);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<LoopEdge> select_loop_edges(SqlConnection& db, MapId map, std::optional<SessionId> session) {
  auto q = db.cached(
      "SELECT e.session_id, e.from_keyframe, e.to_keyframe, e.fitness, a.scan_seq, a.optimized, b.scan_seq, "
      "b.optimized FROM sessions s JOIN edges e ON e.session_id = s.id AND e.type = 'loop' "
      "JOIN keyframes a ON a.session_id = e.session_id AND a.keyframe_id = e.from_keyframe "
      "JOIN keyframes b ON b.session_id = e.session_id AND b.keyframe_id = e.to_keyframe "
      "WHERE s.map_id = ?1 AND (CAST(?2 AS BIGINT) IS NULL OR s.id = ?2) ORDER BY e.session_id, e.id");
  q->bind(1, map);
  if (session) q->bind(2, *session);
  std::vector<LoopEdge> out;
  while (q->step()) {
    LoopEdge l;
    l.session_id = q->column_int(0);
    l.from = static_cast<std::uint64_t>(q->column_int(1));
    l.to = static_cast<std::uint64_t>(q->column_int(2));
    if (!q->column_is_null(3)) l.fitness = q->column_double(3);
    l.from_scan = static_cast<std::uint64_t>(q->column_int(4));
    l.from_position = pose_from_blob(q->column_blob_view(5), "loop keyframe pose").translation();
    l.to_scan = static_cast<std::uint64_t>(q->column_int(6));
    l.to_position = pose_from_blob(q->column_blob_view(7), "loop keyframe pose").translation();
    out.push_back(l);
  }
  return out;
}

}  // namespace artslam::storage
