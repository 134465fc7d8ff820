#include "storage/session_repository.hpp"

#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

constexpr std::string_view kSelect =
    "SELECT s.id, s.map_id, s.name, s.state, s.keep_raw, s.config, s.dataset, s.error, s.expected_scans, "
    "s.scans_received, "
    "(SELECT count(*) FROM scans WHERE session_id = s.id), "
    "(SELECT count(*) FROM frame_poses WHERE session_id = s.id), "
    "(SELECT count(*) FROM keyframes WHERE session_id = s.id), "
    "(SELECT count(*) FROM edges WHERE session_id = s.id), "
    "(SELECT count(*) FROM edges WHERE session_id = s.id AND type = 'loop'), "
    "(SELECT count(*) FROM gps_fixes WHERE session_id = s.id), "
    "(SELECT count(*) FROM imu_samples WHERE session_id = s.id), "
    "s.created_at, s.updated_at, "
    "(SELECT count(*) FROM ground_truth WHERE session_id = s.id), s.localize, "
    "(SELECT count(*) FROM cross_session_edges WHERE session_id = s.id), s.trajectory_version FROM sessions s ";

SessionInfo read_session(SqlStatement& q) {
  SessionInfo s;
  s.id = q.column_int(0);
  s.map_id = q.column_int(1);
  s.name = q.column_text(2);
  s.state = parse_session_state(q.column_text(3));
  s.keep_raw = q.column_int(4) != 0;
  s.config = q.column_text(5);
  s.dataset = q.column_text(6);
  s.error = q.column_text(7);
  if (!q.column_is_null(8)) s.expected_scans = static_cast<std::uint64_t>(q.column_int(8));
  auto count = [&](int i) { return static_cast<std::uint64_t>(q.column_int(i)); };
  s.scans_received = count(9);
  s.scans_in_inbox = count(10);
  s.frames = count(11);
  s.keyframes = count(12);
  s.edges = count(13);
  s.loops = count(14);
  s.gps_fixes = count(15);
  s.imu_samples = count(16);
  s.created_at = q.column_double(17);
  s.updated_at = q.column_double(18);
  s.ground_truth = count(19);
  s.localize = q.column_int(20) != 0;
  s.cross_session_loops = count(21);
  s.trajectory_version = count(22);
  s.loops += s.cross_session_loops;
  return s;
}

std::vector<SessionInfo> read_all(SqlStatement& q) {
  std::vector<SessionInfo> out;
  while (q.step()) out.push_back(read_session(q));
  return out;
}

void run_for_session(SqlConnection& db, std::string_view sql, SessionId session) {
  auto q = db.cached(sql);
  q->bind(1, session);
  q->run();
}

}  // namespace

std::string describe(const SessionInfo& s) { return "session '" + s.name + "' (id " + std::to_string(s.id) + ")"; }

SessionId insert_session(SqlConnection& db, MapId map, const SessionSpec& spec, bool default_keep_raw) {
  if (spec.name.empty()) throw StoreError("a session needs a name", StoreErrc::kInvalid);
  if (select_session(db, map, spec.name))
    throw StoreError("map id " + std::to_string(map) + " has a session named '" + spec.name + "' already",
                     StoreErrc::kConflict);
  auto q = db.cached(
      "INSERT INTO sessions (map_id, name, keep_raw, config, dataset, expected_scans, created_at, updated_at, "
      "localize) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
  const double now = unix_now();
  q->bind(1, map).bind(2, spec.name).bind(3, spec.keep_raw.value_or(default_keep_raw) ? 1 : 0);
  q->bind(4, spec.config).bind(5, spec.dataset);
  if (spec.expected_scans) q->bind(6, static_cast<std::int64_t>(*spec.expected_scans));
  q->bind(7, now).bind(8, now).bind(9, spec.localize ? 1 : 0);
  if (!q->step()) throw StoreError("inserting session '" + spec.name + "' returned no row");
  const SessionId id = q->column_int(0);
  q->run();  // RETURNING rows are stepped to the end
  return id;
}

std::optional<SessionInfo> select_session(SqlConnection& db, SessionId session) {
  auto q = db.cached(std::string(kSelect) + "WHERE s.id = ?");
  q->bind(1, session);
  if (!q->step()) return std::nullopt;
  return read_session(*q);
}

std::optional<SessionInfo> select_session(SqlConnection& db, MapId map, const std::string& name) {
  auto q = db.cached(std::string(kSelect) + "WHERE s.map_id = ? AND s.name = ?");
  q->bind(1, map).bind(2, name);
  if (!q->step()) return std::nullopt;
  return read_session(*q);
}

std::vector<SessionInfo> select_sessions(SqlConnection& db, MapId map) {
  auto q = db.cached(std::string(kSelect) + "WHERE s.map_id = ? ORDER BY s.id");
  q->bind(1, map);
  return read_all(*q);
}

std::vector<SessionInfo> select_sessions(SqlConnection& db, SessionState state) {
  auto q = db.cached(std::string(kSelect) + "WHERE s.state = ? ORDER BY s.id");
  q->bind(1, to_string(state));
  return read_all(*q);
}

SessionInfo require_session(SqlConnection& db, SessionId session) {
  auto s = select_session(db, session);
  if (!s) throw StoreError("no session with id " + std::to_string(session), StoreErrc::kNotFound);
  return *s;
}

SessionHead require_session_head(SqlConnection& db, SessionId session) {
  // On PostgreSQL other processes write too: a writer locks the session's row, so the checks it makes on it
  // (state, names) hold until it commits. SQLite's writer holds the whole file already.
  const bool lock = db.dialect() == SqlDialect::kPostgres && db.in_write_transaction();
  auto q = db.cached(lock ? "SELECT map_id, name, state, keep_raw, localize FROM sessions WHERE id = ? FOR UPDATE"
                          : "SELECT map_id, name, state, keep_raw, localize FROM sessions WHERE id = ?");
  q->bind(1, session);
  if (!q->step()) throw StoreError("no session with id " + std::to_string(session), StoreErrc::kNotFound);
  return SessionHead{session, q->column_int(0), q->column_text(1), parse_session_state(q->column_text(2)),
                     q->column_int(3) != 0, q->column_int(4) != 0};
}

std::string describe(const SessionHead& s) { return "session '" + s.name + "' (id " + std::to_string(s.id) + ")"; }

bool update_session_state(SqlConnection& db, SessionId session, SessionState to, const std::string& error) {
  const SessionHead s = require_session_head(db, session);
  if (s.state == to) return false;
  if (!transition_allowed(s.state, to))
    throw StoreError(describe(s) + " cannot go from " + std::string(to_string(s.state)) + " to " +
                         std::string(to_string(to)),
                     StoreErrc::kConflict);
  auto q = db.cached("UPDATE sessions SET state = ?, error = ?, updated_at = ? WHERE id = ?");
  q->bind(1, to_string(to)).bind(2, to == SessionState::kFailed ? error : std::string()).bind(3, unix_now());
  q->bind(4, session);
  q->run();
  // Retention: raw scans are kept until the session is done, and after that only with keep_raw.
  if (to == SessionState::kDone && !s.keep_raw) run_for_session(db, "DELETE FROM scans WHERE session_id = ?", session);
  return true;
}

void clear_session_results(SqlConnection& db, SessionId session) {
  // Edges first: deleting keyframes would otherwise look up each one's edges.
  run_for_session(db, "DELETE FROM edges WHERE session_id = ?", session);
  run_for_session(db, "DELETE FROM frame_poses WHERE session_id = ?", session);
  run_for_session(db, "DELETE FROM frontend_state WHERE session_id = ?", session);
  run_for_session(db, "DELETE FROM keyframes WHERE session_id = ?", session);  // data and bounds follow
}

void update_session_config(SqlConnection& db, SessionId session, const std::string& config) {
  auto q = db.cached("UPDATE sessions SET config = ?, updated_at = ? WHERE id = ?");
  q->bind(1, config).bind(2, unix_now()).bind(3, session);
  q->run();
}

void update_expected_scans(SqlConnection& db, SessionId session, std::uint64_t count) {
  auto q = db.cached("UPDATE sessions SET expected_scans = ?, updated_at = ? WHERE id = ?");
  q->bind(1, static_cast<std::int64_t>(count)).bind(2, unix_now()).bind(3, session);
  q->run();
}

void touch_session(SqlConnection& db, SessionId session) {
  auto q = db.cached("UPDATE sessions SET updated_at = ? WHERE id = ?");
  q->bind(1, unix_now()).bind(2, session);
  q->run();
}

void delete_session_row(SqlConnection& db, SessionId session) {
  require_session_head(db, session);
  clear_session_results(db, session);
  run_for_session(db, "DELETE FROM sessions WHERE id = ?", session);  // inbox, GPS, IMU cascade
}

}  // namespace artslam::storage
