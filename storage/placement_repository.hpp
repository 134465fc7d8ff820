#pragma once
#include <optional>
#include <span>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// Many drives, one map (issue 17; schema v5): which sessions a session was placed among, how each session is
// in its map's frame, and the loops joining a session's keyframes to earlier sessions' keyframes.

namespace artslam::storage {

void insert_priors(SqlConnection& db, SessionId session, std::span<const SessionId> priors);
std::vector<SessionId> select_priors(SqlConnection& db, SessionId session);  // ascending
void upsert_placement(SqlConnection& db, SessionId session, const PlacementRecord& placement);
std::optional<PlacementRecord> select_placement(SqlConnection& db, SessionId session);
// The map's sessions in its frame (a placement row), done and not localisation-only, but `except`: what a new
// session is placed among.
std::vector<SessionId> select_placed_done_sessions(SqlConnection& db, MapId map, SessionId except);
// Whether any session of the map is in the map frame (a placement row), resp. is the frame (method first).
bool map_has_placed_session(SqlConnection& db, MapId map);
bool map_has_first_session(SqlConnection& db, MapId map);

void upsert_cross_edges(SqlConnection& db, SessionId session, std::span<const CrossSessionEdge> edges);
std::vector<CrossSessionEdge> select_cross_edges(SqlConnection& db, SessionId session);
// Every cross-session loop of the map (or those found by `session`), with positions, by session and keyframe.
std::vector<CrossSessionLoop> select_cross_loops(SqlConnection& db, MapId map, std::optional<SessionId> session);

void clear_placement(SqlConnection& db, SessionId session);  // priors, placement, cross edges (reprocess)

}  // namespace artslam::storage
