#pragma once
#include <optional>
#include <string>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// The sessions table and its state machine. Functions on one connection; the caller holds the lease and
// the transaction (a transition reads, checks and writes: it must run inside one).

namespace artslam::storage {

SessionId insert_session(SqlConnection& db, MapId map, const SessionSpec& spec, bool default_keep_raw);
std::optional<SessionInfo> select_session(SqlConnection& db, SessionId session);
std::optional<SessionInfo> select_session(SqlConnection& db, MapId map, const std::string& name);
std::vector<SessionInfo> select_sessions(SqlConnection& db, MapId map);
std::vector<SessionInfo> select_sessions(SqlConnection& db, SessionState state);
// kNotFound naming the session id.
SessionInfo require_session(SqlConnection& db, SessionId session);

// What write paths need to know of a session, without the counts.
struct SessionHead {
  SessionId id = 0;
  MapId map_id = 0;
  std::string name;
  SessionState state = SessionState::kReceiving;
  bool keep_raw = false;
  bool localize = false;  // its keyframes stay out of the spatial index
};
SessionHead require_session_head(SqlConnection& db, SessionId session);
std::string describe(const SessionHead& s);
// "session 'name' (id N)" for messages.
std::string describe(const SessionInfo& s);

bool update_session_state(SqlConnection& db, SessionId session, SessionState to, const std::string& error);
void clear_session_results(SqlConnection& db, SessionId session);
void update_session_config(SqlConnection& db, SessionId session, const std::string& config);
void update_expected_scans(SqlConnection& db, SessionId session, std::uint64_t count);
void touch_session(SqlConnection& db, SessionId session);  // updated_at = now
void delete_session_row(SqlConnection& db, SessionId session);

}  // namespace artslam::storage
