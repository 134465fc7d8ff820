#include "storage/map_optimizer.hpp"

#include <algorithm>

#include "core/config/config.hpp"
#include "core/graph/edge_information.hpp"
#include "core/loop/session_links.hpp"

namespace artslam::storage {

namespace {

MapOptimizationRecord current(const MapStore& store, const MapOptimizationRecord& r) {
  for (const auto& o : store.map_optimizations(r.map))
    if (o.id == r.id) return o;
  return r;
}

bool has(const std::vector<SessionId>& ids, SessionId id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); }

std::vector<MapKeyframe> map_keyframes(const MapStore& store, SessionId session) {
  std::vector<MapKeyframe> out;
  for (const KeyframeRecord& k : store.load_keyframes(session))
    out.push_back(MapKeyframe{session, k.keyframe->id, k.keyframe->stamp, k.optimized, k.keyframe->cloud});
  return out;
}

CrossSessionEdge edge_of(const Placement& p, const std::vector<MapKeyframe>& mine, const PriorMap& map,
                         const GraphConfig& g) {
  CrossSessionEdge e;
  e.keyframe_id = mine[p.query].keyframe_id;
  e.map_session = map.keyframes[p.map_keyframe].session;
  e.map_keyframe_id = map.keyframes[p.map_keyframe].keyframe_id;
  e.relative = p.relative;
  e.information = edge_information(p.information, loop_noise(g));
  e.fitness = p.fitness;
  return e;
}

// Loops to the sessions of the map mapped at the same time as the joining one (neither was the other's prior, so
// their back ends never compared them; core/loop/session_links.hpp), stored as the joining session's.
std::vector<std::pair<SessionId, CrossSessionEdge>> concurrent_links(const MapStore& store, const MapGraphInput& in,
                                                                     const MapGraphSession& joining) {
  std::vector<std::pair<SessionId, CrossSessionEdge>> out;
  const auto priors = store.session_priors(joining.id);
  auto others = std::make_shared<PriorMap>();
  for (const MapGraphSession& s : in.sessions) {
    if (s.id == joining.id || has(priors, s.id) || has(store.session_priors(s.id), joining.id)) continue;
    // Linked already (the other one joined first and found these loops): not twice.
    if (std::any_of(in.links.begin(), in.links.end(),
                    [&](const MapGraphLink& l) { return l.session == s.id && l.map_session == joining.id; }))
      continue;
    for (auto& k : map_keyframes(store, s.id)) others->keyframes.push_back(std::move(k));
  }
  if (others->keyframes.empty()) return out;
  const std::vector<MapKeyframe> mine = map_keyframes(store, joining.id);
  for (const Placement& p : link_sessions(mine, others, joining.config)) {
    const CrossSessionEdge e = edge_of(p, mine, *others, joining.config.graph);
    // A pair the session has a loop for already (those that placed it after the fact): kept as it is.
    if (std::none_of(in.links.begin(), in.links.end(), [&](const MapGraphLink& l) {
          return l.session == joining.id && l.keyframe == e.keyframe_id && l.map_session == e.map_session &&
                 l.map_keyframe == e.map_keyframe_id;
        }))
      out.emplace_back(joining.id, e);
  }
  return out;
}

// Places the joining session among the map's sessions in its frame (core/loop/session_links.hpp place_session);
// "" when placed, else why not.
std::string place_after_the_fact(MapStore& store, const MapGraphInput& in, const MapOptimizationRecord& pending) {
  const SessionInfo info = store.get_session(pending.session);
  if (info.localize || store.get_placement(pending.session))
    return "session " + std::to_string(pending.session) + " is not in the map's frame";
  SlamConfig config;
  if (!info.config.empty()) apply_yaml(config, info.config, "session " + info.name + " config");
  if (!config.graph.map_graph.enabled) return "graph.map_graph.enabled is off";
  auto map = std::make_shared<PriorMap>();
  for (const MapGraphSession& s : in.sessions)
    for (auto& k : map_keyframes(store, s.id)) map->keyframes.push_back(std::move(k));
  const std::vector<MapKeyframe> mine = map_keyframes(store, pending.session);
  const auto placed = place_session(mine, map, config);
  if (!placed)
    return "session " + std::to_string(pending.session) + " is not in the map's frame and no match against the map's " +
           std::to_string(map->keyframes.size()) + " keyframes was confirmed";
  PlacementRecord r;
  r.method = PlacementMethod::kLidar;
  r.keyframe_id = mine[placed->proposed.query].keyframe_id;
  r.confirmed_keyframe_id = mine[placed->confirmed.query].keyframe_id;
  r.map_session = map->keyframes[placed->proposed.map_keyframe].session;
  r.map_keyframe_id = map->keyframes[placed->proposed.map_keyframe].keyframe_id;
  r.fitness = placed->proposed.fitness;
  r.overlap = placed->proposed.overlap;
  r.scan_context_distance = placed->proposed.scan_context_distance;
  r.searches = placed->searches;
  const std::vector<CrossSessionEdge> edges{edge_of(placed->proposed, mine, *map, config.graph),
                                            edge_of(placed->confirmed, mine, *map, config.graph)};
  const Eigen::Isometry3d T = placed->proposed.pose * mine[placed->proposed.query].pose.inverse();
  store.place_late(pending.id, pending.session, r, edges, T);
  return "";
}

}  // namespace

MapOptimizationRecord run_map_optimization(MapStore& store, const MapOptimizationRecord& pending) {
  // A retry per optimisation that may commit in between; a map is rarely joined that often at once.
  for (int attempt = 0; attempt < 8; ++attempt) {
    MapGraphInput in = store.map_graph(pending.map);
    const auto joining = std::find_if(in.sessions.begin(), in.sessions.end(),
                                      [&](const MapGraphSession& s) { return s.id == pending.session; });
    if (joining == in.sessions.end()) {
      // Not in the map frame: it had nothing to be placed in while it ran; placed now, it joins (the next round).
      const std::string why = place_after_the_fact(store, in, pending);
      if (why.empty()) continue;
      store.close_map_optimization(pending.id, MapOptimizationState::kSkipped, why);
      return current(store, pending);
    }
    const GraphConfig& g = joining->config.graph;
    if (!g.map_graph.enabled) {
      store.close_map_optimization(pending.id, MapOptimizationState::kSkipped, "graph.map_graph.enabled is off");
      return current(store, pending);
    }
    MapGraphResult result;
    std::vector<std::pair<SessionId, CrossSessionEdge>> links;
    try {
      links = concurrent_links(store, in, *joining);
      for (const auto& [session, e] : links)
        in.links.push_back(MapGraphLink{session, e.keyframe_id, e.map_session, e.map_keyframe_id, e.relative, e.information});
      result = optimize_map_graph(in.sessions, in.links, pending.session, g.map_graph, g.max_iterations);
    } catch (const std::exception& e) {
      store.close_map_optimization(pending.id, MapOptimizationState::kFailed, e.what());
      return current(store, pending);
    }
    try {
      store.apply_map_optimization(pending.id, in.graph_version, result, links);
      return current(store, pending);
    } catch (const StoreError& e) {
      if (e.code() != StoreErrc::kConflict) throw;
    }
  }
  store.close_map_optimization(pending.id, MapOptimizationState::kFailed, "the map kept moving while it was solved");
  return current(store, pending);
}

std::vector<MapOptimizationRecord> run_pending_map_optimizations(MapStore& store, std::optional<MapId> map) {
  std::vector<MapOptimizationRecord> out;
  for (const auto& r : store.runnable_map_optimizations(map)) out.push_back(run_map_optimization(store, r));
  return out;
}

}  // namespace artslam::storage
