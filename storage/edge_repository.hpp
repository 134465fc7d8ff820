#pragma once
#include <span>
#include <vector>

#include "storage/records.hpp"
#include "storage/sqlite.hpp"

// Pose-graph edges of a session, one row per (type, from, to): re-putting an edge overwrites it.

namespace artslam::storage {

void upsert_edges(Database& db, SessionId session, std::span<const EdgeRecord> edges);
std::vector<EdgeRecord> select_edges(Database& db, SessionId session);

}  // namespace artslam::storage
