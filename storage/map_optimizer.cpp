#include "storage/map_optimizer.hpp"

#include <algorithm>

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
    if (std::any_of(in.links.begin(), in.links.end(), [&](const MapGraphLink& l) {
          return (l.session == s.id && l.map_session == joining.id) || (l.session == joining.id && l.map_session == s.id);
        }))
      continue;
    for (auto& k : map_keyframes(store, s.id)) others->keyframes.push_back(std::move(k));
  }
  if (others->keyframes.empty()) return out;
  const std::vector<MapKeyframe> mine = map_keyframes(store, joining.id);
  for (const Placement& p : link_sessions(mine, others, joining.config)) {
    const MapKeyframe& to = others->keyframes[p.map_keyframe];
    CrossSessionEdge e;
    e.keyframe_id = mine[p.query].keyframe_id;
    e.map_session = to.session;
    e.map_keyframe_id = to.keyframe_id;
    e.relative = p.relative;
    e.information = edge_information(p.information, loop_noise(joining.config.graph));
    e.fitness = p.fitness;
    out.emplace_back(joining.id, e);
  }
  return out;
}

}  // namespace

MapOptimizationRecord run_map_optimization(MapStore& store, const MapOptimizationRecord& pending) {
  // A retry per optimisation that may commit in between; a map is rarely joined that often at once.
  for (int attempt = 0; attempt < 8; ++attempt) {
    MapGraphInput in = store.map_graph(pending.map);
    const auto joining = std::find_if(in.sessions.begin(), in.sessions.end(),
                                      [&](const MapGraphSession& s) { return s.id == pending.session; });
    if (joining == in.sessions.end()) {
      store.close_map_optimization(pending.id, MapOptimizationState::kSkipped,
                                   "session " + std::to_string(pending.session) + " is not in the map's frame");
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
