#include "storage/map_graph_repository.hpp"

#include <map>

#include "core/config/config.hpp"
#include "storage/blob_codec.hpp"
#include "storage/edge_repository.hpp"
#include "storage/keyframe_repository.hpp"
#include "storage/placement_repository.hpp"
#include "storage/session_repository.hpp"
#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {

constexpr std::string_view kSelect =
    "SELECT id, map_id, session_id, state, requested_at, finished_at, sessions, free_keyframes, fixed_keyframes, "
    "edges, iterations, initial_cost, final_cost, ms, max_shift, error, links FROM map_optimizations ";

MapOptimizationRecord read_optimization(const SqlStatement& q) {
  MapOptimizationRecord r;
  r.id = q.column_int(0);
  r.map = q.column_int(1);
  r.session = q.column_int(2);
  r.state = parse_map_optimization_state(q.column_text(3));
  r.requested_at = q.column_double(4);
  if (!q.column_is_null(5)) r.finished_at = q.column_double(5);
  const auto count = [&](int c) { return q.column_is_null(c) ? std::size_t{0} : static_cast<std::size_t>(q.column_int(c)); };
  const auto real = [&](int c) { return q.column_is_null(c) ? 0.0 : q.column_double(c); };
  r.sessions = count(6);
  r.free_keyframes = count(7);
  r.fixed_keyframes = count(8);
  r.edges = count(9);
  r.iterations = static_cast<int>(count(10));
  r.initial_cost = real(11);
  r.final_cost = real(12);
  r.ms = real(13);
  r.max_shift = real(14);
  r.error = q.column_text(15);
  r.links = count(16);
  return r;
}

std::vector<MapOptimizationRecord> read_all(SqlStatement& q) {
  std::vector<MapOptimizationRecord> out;
  while (q.step()) out.push_back(read_optimization(q));
  return out;
}

std::int64_t map_graph_version(SqlConnection& db, MapId map) {
  auto q = db.cached("SELECT graph_version FROM maps WHERE id = ?");
  q->bind(1, map);
  if (!q->step()) throw StoreError("no map with id " + std::to_string(map), StoreErrc::kNotFound);
  return q->column_int(0);
}

std::uint64_t session_trajectory_version(SqlConnection& db, SessionId session) {
  auto q = db.cached("SELECT trajectory_version FROM sessions WHERE id = ?");
  q->bind(1, session);
  if (!q->step()) throw StoreError("no session with id " + std::to_string(session), StoreErrc::kNotFound);
  return static_cast<std::uint64_t>(q->column_int(0));
}

MapOptimizationRecord require_optimization(SqlConnection& db, MapOptimizationId id) {
  static const std::string sql = std::string(kSelect) + "WHERE id = ?";
  auto q = db.cached(sql);
  q->bind(1, id);
  auto rows = read_all(*q);
  if (rows.empty()) throw StoreError("no map optimisation with id " + std::to_string(id), StoreErrc::kNotFound);
  return rows.front();
}

// A new version of `head`'s trajectory made by optimisation `id`: the keyframes it moves keep their poses in the
// version they leave (trajectory_versions), take `poses`, and the session's version goes up.
void write_trajectory_version(SqlConnection& db, const SessionHead& head, MapOptimizationId id,
                              const std::vector<KeyframePose>& poses, double now) {
  const std::uint64_t version = session_trajectory_version(db, head.id);
  for (const KeyframePose& p : poses) {
    auto keep = db.cached(
        "INSERT INTO trajectory_versions (session_id, keyframe_id, version, optimized) "
        "SELECT session_id, keyframe_id, ?, optimized FROM keyframes WHERE session_id = ? AND keyframe_id = ? "
        "ON CONFLICT DO NOTHING");
    keep->bind(1, static_cast<std::int64_t>(version)).bind(2, head.id).bind(3, static_cast<std::int64_t>(p.id));
    keep->run();
  }
  update_optimized(db, head, poses);
  auto bump = db.cached("UPDATE sessions SET trajectory_version = ? WHERE id = ?");
  bump->bind(1, static_cast<std::int64_t>(version + 1)).bind(2, head.id);
  bump->run();
  auto made = db.cached(
      "INSERT INTO session_versions (session_id, version, optimization_id, created_at) VALUES (?, ?, ?, ?)");
  made->bind(1, head.id).bind(2, static_cast<std::int64_t>(version + 1)).bind(3, id).bind(4, now);
  made->run();
}

void bump_graph_version(SqlConnection& db, MapId map) {
  auto q = db.cached("UPDATE maps SET graph_version = graph_version + 1 WHERE id = ?");
  q->bind(1, map);
  q->run();
}

}  // namespace

std::optional<MapOptimizationId> request_map_optimization(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "INSERT INTO map_optimizations (map_id, session_id, state, requested_at) "
      "SELECT s.map_id, s.id, 'pending', ? FROM sessions s WHERE s.id = ? AND s.localize = 0 "
      "AND (EXISTS (SELECT 1 FROM cross_session_edges c WHERE c.session_id = s.id) "
      // not in the map frame while the map has sessions that are: it may be placed among them now
      "OR (NOT EXISTS (SELECT 1 FROM session_placements p WHERE p.session_id = s.id) AND EXISTS (SELECT 1 FROM "
      "sessions o JOIN session_placements q ON q.session_id = o.id WHERE o.map_id = s.map_id AND o.id <> s.id "
      "AND o.state = 'done' AND o.localize = 0))) "
      "AND NOT EXISTS (SELECT 1 FROM map_optimizations o WHERE o.session_id = s.id AND o.state = 'pending') "
      "RETURNING id");
  q->bind(1, unix_now()).bind(2, session);
  if (!q->step()) return std::nullopt;
  const MapOptimizationId id = q->column_int(0);
  q->run();
  return id;
}

std::vector<MapOptimizationRecord> select_map_optimizations(SqlConnection& db, std::optional<MapId> map,
                                                            std::optional<MapOptimizationState> state) {
  static const std::string sql = std::string(kSelect) + "WHERE (CAST(?1 AS BIGINT) IS NULL OR map_id = ?1) AND (CAST(?2 AS TEXT) IS NULL OR state = ?2) ORDER BY id";
  auto q = db.cached(sql);
  if (map) q->bind(1, *map);
  if (state) q->bind(2, to_string(*state));
  return read_all(*q);
}

std::vector<MapOptimizationRecord> select_runnable_map_optimizations(SqlConnection& db, std::optional<MapId> map) {
  static const std::string sql = std::string(kSelect) +
                                 "WHERE state = 'pending' AND (CAST(?1 AS BIGINT) IS NULL OR map_id = ?1) AND EXISTS "
                                 "(SELECT 1 FROM sessions s WHERE s.id = session_id AND s.state = 'done') ORDER BY id";
  auto q = db.cached(sql);
  if (map) q->bind(1, *map);
  return read_all(*q);
}

MapGraphInput select_map_graph(SqlConnection& db, MapId map) {
  MapGraphInput in;
  in.graph_version = map_graph_version(db, map);
  for (const SessionId id : select_placed_done_sessions(db, map, 0)) {
    const SessionInfo info = require_session(db, id);
    MapGraphSession s;
    s.id = id;
    if (!info.config.empty()) apply_yaml(s.config, info.config, "session " + info.name + " config");
    for (const KeyframeSummary& k : select_keyframe_summaries(db, id))
      s.keyframes.push_back(MapGraphKeyframe{k.id, k.stamp, k.optimized});
    s.edges = select_edges(db, id);
    for (const CrossSessionEdge& e : select_cross_edges(db, id))
      in.links.push_back(MapGraphLink{id, e.keyframe_id, e.map_session, e.map_keyframe_id, e.relative, e.information});
    in.sessions.push_back(std::move(s));
  }
  return in;
}

bool apply_map_optimization(SqlConnection& db, MapOptimizationId id, std::int64_t graph_version,
                            const MapGraphResult& result, const std::vector<std::pair<SessionId, CrossSessionEdge>>& links) {
  const MapOptimizationRecord row = require_optimization(db, id);
  if (row.state != MapOptimizationState::kPending) return false;
  if (map_graph_version(db, row.map) != graph_version)
    throw StoreError("map optimisation " + std::to_string(id) + ": the map's graph moved since it was read",
                     StoreErrc::kConflict);

  for (const auto& [session, edge] : links) upsert_cross_edges(db, session, std::span<const CrossSessionEdge>(&edge, 1));
  std::map<SessionId, std::vector<KeyframePose>> by_session;
  for (const MapGraphPose& p : result.poses) by_session[p.session].push_back(KeyframePose{p.keyframe, p.pose});
  const double now = unix_now();
  for (const auto& [session, poses] : by_session) {
    const SessionHead head = require_session_head(db, session);
    if (head.map_id != row.map)
      throw StoreError("map optimisation " + std::to_string(id) + " moves session " + std::to_string(session) +
                           " of another map",
                       StoreErrc::kInvalid);
    write_trajectory_version(db, head, id, poses, now);
  }
  auto done = db.cached(
      "UPDATE map_optimizations SET state = 'done', finished_at = ?, sessions = ?, free_keyframes = ?, "
      "fixed_keyframes = ?, edges = ?, iterations = ?, initial_cost = ?, final_cost = ?, ms = ?, max_shift = ?, "
      "links = ? WHERE id = ?");
  done->bind(1, now)
      .bind(2, static_cast<std::int64_t>(result.sessions))
      .bind(3, static_cast<std::int64_t>(result.free_keyframes))
      .bind(4, static_cast<std::int64_t>(result.fixed_keyframes))
      .bind(5, static_cast<std::int64_t>(result.edges))
      .bind(6, result.summary.iterations)
      .bind(7, result.summary.initial_cost)
      .bind(8, result.summary.final_cost)
      .bind(9, result.summary.ms)
      .bind(10, result.max_shift)
      .bind(11, static_cast<std::int64_t>(links.size()))
      .bind(12, id);
  done->run();
  bump_graph_version(db, row.map);
  return true;
}

bool place_late(SqlConnection& db, MapOptimizationId id, SessionId session, const PlacementRecord& placement,
                const std::vector<CrossSessionEdge>& edges, const Eigen::Isometry3d& T) {
  if (require_optimization(db, id).state != MapOptimizationState::kPending) return false;
  if (select_placement(db, session)) return false;  // placed already (a run before a crash got this far)
  const SessionHead head = require_session_head(db, session);
  std::vector<KeyframePose> poses;
  for (const KeyframeSummary& k : select_keyframe_summaries(db, session)) poses.push_back(KeyframePose{k.id, T * k.optimized});
  write_trajectory_version(db, head, id, poses, unix_now());
  upsert_placement(db, session, placement);
  upsert_cross_edges(db, session, edges);
  bump_graph_version(db, head.map_id);
  return true;
}

void close_map_optimization(SqlConnection& db, MapOptimizationId id, MapOptimizationState state, const std::string& why) {
  if (state != MapOptimizationState::kFailed && state != MapOptimizationState::kSkipped)
    throw StoreError("a map optimisation is closed as failed or skipped", StoreErrc::kInvalid);
  auto q = db.cached("UPDATE map_optimizations SET state = ?, finished_at = ?, error = ? WHERE id = ? AND state = 'pending'");
  q->bind(1, to_string(state)).bind(2, unix_now()).bind(3, why).bind(4, id);
  q->run();
}

std::vector<TrajectoryVersion> select_trajectory_versions(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "SELECT version, optimization_id, created_at FROM session_versions WHERE session_id = ? ORDER BY version");
  q->bind(1, session);
  std::vector<TrajectoryVersion> out;
  while (q->step()) {
    TrajectoryVersion v;
    v.version = static_cast<std::uint64_t>(q->column_int(0));
    if (!q->column_is_null(1)) v.optimization = q->column_int(1);
    v.created_at = q->column_double(2);
    out.push_back(v);
  }
  return out;
}

std::vector<KeyframePose> select_keyframe_poses(SqlConnection& db, SessionId session, std::uint64_t version) {
  const std::uint64_t latest = session_trajectory_version(db, session);
  if (version > latest)
    throw StoreError("session " + std::to_string(session) + " has no trajectory version " + std::to_string(version) +
                         " (its latest is " + std::to_string(latest) + ")",
                     StoreErrc::kNotFound);
  std::vector<KeyframePose> out;
  std::map<std::uint64_t, std::size_t> index;
  for (const KeyframeSummary& k : select_keyframe_summaries(db, session)) {
    index[k.id] = out.size();
    out.push_back(KeyframePose{k.id, k.optimized});
  }
  if (version == latest) return out;
  // Rows in descending version: the last one written for a keyframe is its smallest version >= `version`.
  auto q = db.cached(
      "SELECT keyframe_id, optimized FROM trajectory_versions WHERE session_id = ? AND version >= ? "
      "ORDER BY keyframe_id, version DESC");
  q->bind(1, session).bind(2, static_cast<std::int64_t>(version));
  while (q->step()) {
    const auto it = index.find(static_cast<std::uint64_t>(q->column_int(0)));
    if (it != index.end()) out[it->second].pose = pose_from_blob(q->column_blob_view(1), "trajectory version pose");
  }
  return out;
}

MapHistory select_map_history(SqlConnection& db, MapId map) {
  MapHistory h;
  h.graph_version = map_graph_version(db, map);
  h.optimizations = select_map_optimizations(db, map, std::nullopt);
  for (const SessionInfo& s : select_sessions(db, map)) {
    if (s.trajectory_version == 0) continue;
    SessionHistory sh;
    sh.session = s.id;
    sh.trajectory_version = s.trajectory_version;
    sh.versions = select_trajectory_versions(db, s.id);
    auto q = db.cached("SELECT keyframe_id, version, optimized FROM trajectory_versions WHERE session_id = ? "
                       "ORDER BY keyframe_id, version");
    q->bind(1, s.id);
    while (q->step())
      sh.poses.push_back(KeyframeVersion{static_cast<std::uint64_t>(q->column_int(0)), static_cast<std::uint64_t>(q->column_int(1)),
                                         pose_from_blob(q->column_blob_view(2), "trajectory version pose")});
    h.sessions.push_back(std::move(sh));
  }
  return h;
}

void restore_map_history(SqlConnection& db, MapId map, const MapHistory& h) {
  {
    auto q = db.cached("DELETE FROM map_optimizations WHERE map_id = ?");
    q->bind(1, map);
    q->run();
  }
  std::map<MapOptimizationId, MapOptimizationId> ids;
  for (const MapOptimizationRecord& o : h.optimizations) {
    auto q = db.cached(
        "INSERT INTO map_optimizations (map_id, session_id, state, requested_at, finished_at, sessions, free_keyframes, "
        "fixed_keyframes, edges, iterations, initial_cost, final_cost, ms, max_shift, error, links) "
        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING id");
    q->bind(1, map).bind(2, o.session).bind(3, to_string(o.state)).bind(4, o.requested_at);
    if (o.finished_at) q->bind(5, *o.finished_at);
    q->bind(6, static_cast<std::int64_t>(o.sessions)).bind(7, static_cast<std::int64_t>(o.free_keyframes));
    q->bind(8, static_cast<std::int64_t>(o.fixed_keyframes)).bind(9, static_cast<std::int64_t>(o.edges));
    q->bind(10, o.iterations).bind(11, o.initial_cost).bind(12, o.final_cost).bind(13, o.ms).bind(14, o.max_shift);
    q->bind(15, o.error).bind(16, static_cast<std::int64_t>(o.links));
    if (!q->step()) throw StoreError("map optimisation not restored", StoreErrc::kInvalid);
    ids[o.id] = q->column_int(0);
    q->run();
  }
  for (const SessionHistory& s : h.sessions) {
    const SessionHead head = require_session_head(db, s.session);
    if (head.map_id != map)
      throw StoreError("session " + std::to_string(s.session) + " is not of map " + std::to_string(map), StoreErrc::kInvalid);
    for (const TrajectoryVersion& v : s.versions) {
      auto q = db.cached(
          "INSERT INTO session_versions (session_id, version, optimization_id, created_at) VALUES (?, ?, ?, ?)");
      q->bind(1, s.session).bind(2, static_cast<std::int64_t>(v.version));
      if (v.optimization && ids.count(*v.optimization)) q->bind(3, ids.at(*v.optimization));
      q->bind(4, v.created_at);
      q->run();
    }
    for (const KeyframeVersion& k : s.poses) {
      auto q = db.cached(
          "INSERT INTO trajectory_versions (session_id, keyframe_id, version, optimized) VALUES (?, ?, ?, ?)");
      q->bind(1, s.session).bind(2, static_cast<std::int64_t>(k.keyframe_id)).bind(3, static_cast<std::int64_t>(k.version));
      q->bind_blob(4, pose_blob(k.pose));
      q->run();
    }
    auto q = db.cached("UPDATE sessions SET trajectory_version = ? WHERE id = ?");
    q->bind(1, static_cast<std::int64_t>(s.trajectory_version)).bind(2, s.session);
    q->run();
  }
  auto q = db.cached("UPDATE maps SET graph_version = ? WHERE id = ?");
  q->bind(1, h.graph_version).bind(2, map);
  q->run();
}

void clear_trajectory_versions(SqlConnection& db, SessionId session) {
  for (const char* sql : {"DELETE FROM trajectory_versions WHERE session_id = ?", "DELETE FROM session_versions WHERE session_id = ?",
                          "UPDATE sessions SET trajectory_version = 0 WHERE id = ?"}) {
    auto q = db.cached(sql);
    q->bind(1, session);
    q->run();
  }
  auto q = db.cached(
      "UPDATE map_optimizations SET state = 'skipped', finished_at = ?, error = 'its session was reprocessed' "
      "WHERE session_id = ? AND state = 'pending'");
  q->bind(1, unix_now()).bind(2, session);
  q->run();
}

}  // namespace artslam::storage
