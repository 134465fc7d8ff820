#pragma once
#include <optional>
#include <string>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

namespace artslam::storage {

// Session leases (records.hpp SessionLease): the SQL behind MapStore::claim_session and the rest. Callers hold
// a write transaction for the writes; on PostgreSQL the session's row is locked first (require_session_head),
// so a claim's read-check-write is serial per session across processes.

// The database's clock, Unix seconds: the one clock every process sharing the store agrees on.
double database_now(SqlConnection& db);

// True if `owner` holds the lease now (claimed from nobody, from an expired or released lease, from itself, or
// renewed); false if another owner's lease runs, or the session is done or failed.
bool upsert_lease(SqlConnection& db, SessionId session, const std::string& owner, double seconds);
bool delete_lease(SqlConnection& db, SessionId session, const std::string& owner);  // true if it was `owner`'s
// StoreError kLeaseLost unless `owner` holds the session's lease and it runs (the caller locked the session row).
void require_lease(SqlConnection& db, SessionId session, const std::string& owner);
std::optional<SessionLease> select_lease(SqlConnection& db, SessionId session);
// Sessions with work that no live lease holds: processing ones, and receiving ones with a scan beyond the last
// one processed (each a max over an index: the poll's cost does not grow with the drives).
std::vector<SessionId> select_unclaimed_sessions(SqlConnection& db);
std::vector<LeaseEvent> select_lease_log(SqlConnection& db, std::optional<SessionId> session);

}  // namespace artslam::storage
