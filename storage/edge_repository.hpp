#pragma once
#include <optional>
#include <span>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// Pose-graph edges of a session, one row per (type, from, to): re-putting an edge overwrites it.

namespace artslam::storage {

void upsert_edges(SqlConnection& db, SessionId session, std::span<const EdgeRecord> edges);
std::vector<EdgeRecord> select_edges(SqlConnection& db, SessionId session);
// The loop edges of every session of a map (or of `session`) with their keyframes' scans and optimised
// positions, by session then insertion order.
std::vector<LoopEdge> select_loop_edges(SqlConnection& db, MapId map, std::optional<SessionId> session);

}  // namespace artslam::storage
