#include "storage/lease_repository.hpp"

#include <cmath>

#include "storage/session_repository.hpp"

namespace artslam::storage {

double database_now(SqlConnection& db) {
  // julianday('now') has millisecond resolution; PostgreSQL's epoch is numeric since 14, hence the cast.
  auto q = db.cached(db.dialect() == SqlDialect::kSqlite
                         ? "SELECT (julianday('now') - 2440587.5) * 86400.0"
                         : "SELECT CAST(extract(epoch FROM clock_timestamp()) AS DOUBLE PRECISION)");
  if (!q->step()) throw StoreError("the database gave no time");
  return q->column_double(0);
}

bool upsert_lease(SqlConnection& db, SessionId session, const std::string& owner, double seconds) {
  if (owner.empty()) throw StoreError("a lease needs an owner", StoreErrc::kInvalid);
  if (!std::isfinite(seconds) || seconds <= 0)
    throw StoreError("a lease of " + std::to_string(seconds) + " s: it must be positive", StoreErrc::kInvalid);
  const SessionHead s = require_session_head(db, session);  // locks the session's row on PostgreSQL
  if (s.state == SessionState::kDone || s.state == SessionState::kFailed) return false;
  const double now = database_now(db);
  const auto current = select_lease(db, session);
  if (current && current->owner != owner && current->expires_at > now) return false;
  const bool renewal = current && current->owner == owner && current->expires_at > now;
  {
    auto q = db.cached(
        "INSERT INTO session_leases (session_id, owner, claimed_at, expires_at) VALUES (?, ?, ?, ?) "
        "ON CONFLICT (session_id) DO UPDATE SET owner = excluded.owner, claimed_at = excluded.claimed_at, "
        "expires_at = excluded.expires_at");
    q->bind(1, session).bind(2, owner).bind(3, renewal ? current->claimed_at : now).bind(4, now + seconds);
    q->run();
  }
  if (!renewal) {
    auto q = db.cached(
        "INSERT INTO lease_log (session_id, owner, event, previous_owner, previous_expires_at, at) "
        "VALUES (?, ?, 'claim', ?, ?, ?)");
    q->bind(1, session).bind(2, owner).bind(3, current ? current->owner : std::string());
    q->bind(4, current ? current->expires_at : 0.0).bind(5, now);
    q->run();
  }
  return true;
}

bool delete_lease(SqlConnection& db, SessionId session, const std::string& owner) {
  require_session_head(db, session);
  {
    auto q = db.cached("DELETE FROM session_leases WHERE session_id = ? AND owner = ?");
    q->bind(1, session).bind(2, owner);
    q->run();
  }
  if (db.changes() == 0) return false;
  auto q = db.cached("INSERT INTO lease_log (session_id, owner, event, at) VALUES (?, ?, 'release', ?)");
  q->bind(1, session).bind(2, owner).bind(3, database_now(db));
  q->run();
  return true;
}

void require_lease(SqlConnection& db, SessionId session, const std::string& owner) {
  const auto lease = select_lease(db, session);
  const double now = database_now(db);
  if (lease && lease->owner == owner && lease->expires_at > now) return;
  const std::string why = !lease                    ? "nobody holds it"
                          : lease->owner != owner   ? "it is held by " + lease->owner
                                                    : "its lease ran out " + std::to_string(now - lease->expires_at) + " s ago";
  throw StoreError("session " + std::to_string(session) + ": " + owner + " no longer holds it (" + why +
                       "): nothing written",
                   StoreErrc::kLeaseLost);
}

std::optional<SessionLease> select_lease(SqlConnection& db, SessionId session) {
  auto q = db.cached("SELECT owner, claimed_at, expires_at FROM session_leases WHERE session_id = ?");
  q->bind(1, session);
  if (!q->step()) return std::nullopt;
  return SessionLease{session, q->column_text(0), q->column_double(1), q->column_double(2)};
}

std::vector<SessionId> select_unclaimed_sessions(SqlConnection& db) {
  const double now = database_now(db);
  auto q = db.cached(
      "SELECT s.id FROM sessions s LEFT JOIN session_leases l ON l.session_id = s.id "
      "WHERE (l.session_id IS NULL OR l.expires_at <= ?) AND (s.state = 'processing' OR (s.state = 'receiving' AND "
      "(SELECT max(seq) FROM scans c WHERE c.session_id = s.id) > "
      "coalesce((SELECT max(seq) FROM frame_poses f WHERE f.session_id = s.id), -1))) ORDER BY s.id");
  q->bind(1, now);
  std::vector<SessionId> out;
  while (q->step()) out.push_back(q->column_int(0));
  return out;
}

std::vector<LeaseEvent> select_lease_log(SqlConnection& db, std::optional<SessionId> session) {
  auto q = db.cached(
      "SELECT id, session_id, owner, event, previous_owner, at, previous_expires_at FROM lease_log "
      "WHERE CAST(?1 AS BIGINT) IS NULL OR session_id = ?1 ORDER BY id");
  if (session) q->bind(1, *session);
  std::vector<LeaseEvent> out;
  while (q->step())
    out.push_back(LeaseEvent{q->column_int(0), q->column_int(1), q->column_text(2), q->column_text(3),
                             q->column_text(4), q->column_double(5), q->column_double(6)});
  return out;
}

}  // namespace artslam::storage
