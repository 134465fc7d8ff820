#pragma once
#include <optional>
#include <vector>

#include "storage/records.hpp"
#include "storage/sql.hpp"

// The map-level graph (issue 17; schema v6): the optimisations of a map's sessions together and the earlier
// versions of the trajectories they moved. Functions on one connection; the caller holds the transaction.

namespace artslam::storage {

// Asks for an optimisation of `session`'s map, now that it is done, if it joined the map (not localisation-only,
// with loops to earlier sessions' keyframes). At most one pending per session: the new one's id, if asked now.
std::optional<MapOptimizationId> request_map_optimization(SqlConnection& db, SessionId session);

// Of `map` (or every map), in `state` (or any), in request order.
std::vector<MapOptimizationRecord> select_map_optimizations(SqlConnection& db, std::optional<MapId> map,
                                                            std::optional<MapOptimizationState> state);
// Pending ones whose joining session is done: what may run now.
std::vector<MapOptimizationRecord> select_runnable_map_optimizations(SqlConnection& db, std::optional<MapId> map);

// The map's graph as an optimisation reads it (call inside a read snapshot).
MapGraphInput select_map_graph(SqlConnection& db, MapId map);

// Writes the result of optimisation `id` as a new version of every session it moved (their previous poses kept in
// trajectory_versions), the spatial index following. false, changing nothing, when it is no longer pending
// (another process applied it); StoreError kConflict when the map's graph version is no longer `graph_version`
// (another optimisation moved the map since it was read: solve again).
// `links`: loops it found between sessions mapped at the same time (session, edge), stored with it.
bool apply_map_optimization(SqlConnection& db, MapOptimizationId id, std::int64_t graph_version,
                            const MapGraphResult& result,
                            const std::vector<std::pair<SessionId, CrossSessionEdge>>& links = {});
// Places `session` (not in the map frame) while optimisation `id` is pending: its poses moved by T into the map
// frame as a new version, its lidar placement and the loops that made it. false when the optimisation is no
// longer pending or the session is placed already.
bool place_late(SqlConnection& db, MapOptimizationId id, SessionId session, const PlacementRecord& placement,
                const std::vector<CrossSessionEdge>& edges, const Eigen::Isometry3d& T);
// Ends a pending optimisation as failed or skipped, with why.
void close_map_optimization(SqlConnection& db, MapOptimizationId id, MapOptimizationState state, const std::string& why);

std::vector<TrajectoryVersion> select_trajectory_versions(SqlConnection& db, SessionId session);
// Every keyframe's map-frame pose in `version` of its session's trajectory (kNotFound beyond the latest).
std::vector<KeyframePose> select_keyframe_poses(SqlConnection& db, SessionId session, std::uint64_t version);

MapHistory select_map_history(SqlConnection& db, MapId map);
void restore_map_history(SqlConnection& db, MapId map, const MapHistory& history);

// A reprocess starts the trajectory over: earlier versions go, pending optimisations it asked for are skipped.
void clear_trajectory_versions(SqlConnection& db, SessionId session);

}  // namespace artslam::storage
