#include "storage/map_optimizer.hpp"

#include <algorithm>

namespace artslam::storage {

namespace {

MapOptimizationRecord current(const MapStore& store, const MapOptimizationRecord& r) {
  for (const auto& o : store.map_optimizations(r.map))
    if (o.id == r.id) return o;
  return r;
}

}  // namespace

MapOptimizationRecord run_map_optimization(MapStore& store, const MapOptimizationRecord& pending) {
  // A retry per optimisation that may commit in between; a map is rarely joined that often at once.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const MapGraphInput in = store.map_graph(pending.map);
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
    try {
      result = optimize_map_graph(in.sessions, in.links, pending.session, g.map_graph, g.max_iterations);
    } catch (const std::exception& e) {
      store.close_map_optimization(pending.id, MapOptimizationState::kFailed, e.what());
      return current(store, pending);
    }
    try {
      store.apply_map_optimization(pending.id, in.graph_version, result);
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
