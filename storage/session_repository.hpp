#pragma once
#include <optional>
#include <string>
#include <vector>

#include "storage/records.hpp"
#include "storage/sqlite.hpp"

// The sessions table and its state machine. Functions on one connection; the caller holds the lease and
// the transaction (a transition reads, checks and writes: it must run inside one).

namespace artslam::storage {

SessionId insert_session(Database& db, MapId map, const SessionSpec& spec, bool default_keep_raw);
std::optional<SessionInfo> select_session(Database& db, SessionId session);
std::optional<SessionInfo> select_session(Database& db, MapId map, const std::string& name);
std::vector<SessionInfo> select_sessions(Database& db, MapId map);
std::vector<SessionInfo> select_sessions(Database& db, SessionState state);
// kNotFound naming the session id.
SessionInfo require_session(Database& db, SessionId session);

// What write paths need to know of a session, without the counts.
struct SessionHead {
  SessionId id = 0;
  MapId map_id = 0;
  std::string name;
  SessionState state = SessionState::kReceiving;
  bool keep_raw = false;
};
SessionHead require_session_head(Database& db, SessionId session);
std::string describe(const SessionHead& s);
// "session 'name' (id N)" for messages.
std::string describe(const SessionInfo& s);

bool update_session_state(Database& db, SessionId session, SessionState to, const std::string& error);
void clear_session_results(Database& db, SessionId session);
void update_session_config(Database& db, SessionId session, const std::string& config);
void update_expected_scans(Database& db, SessionId session, std::uint64_t count);
void touch_session(Database& db, SessionId session);  // updated_at = now
void delete_session_row(Database& db, SessionId session);

}  // namespace artslam::storage
