#pragma once
#include <optional>
#include <vector>

#include "storage/map_store.hpp"

namespace artslam::storage {

// Runs a pending map-level optimisation (MapStore: the map-level graph): reads the map's graph in one snapshot,
// solves the window around the joining session under that session's config (graph.map_graph,
// graph.max_iterations; core/graph/map_graph.hpp) and applies it as new trajectory versions in one transaction.
// Sessions of the map mapped at the same time as the joining one (neither the other's prior) are first linked to
// it where they overlap (core/loop/session_links.hpp): those loops are stored with it and solved with the rest.
// If another optimisation moved the map in between, it reads and solves again. Deterministic: the same stored
// graph gives the same result, so a process killed half-way leaves the optimisation pending and the next run
// (after a restart) writes what the first would have. Skipped when the joining session is not in the map frame
// or its config turns the map graph off; failed (recorded, not thrown) when the stored graph cannot be solved.
// Returns the optimisation as it ended.
MapOptimizationRecord run_map_optimization(MapStore& store, const MapOptimizationRecord& pending);

// Every runnable optimisation (of `map`, or of every map), oldest first; returns them as they ended.
std::vector<MapOptimizationRecord> run_pending_map_optimizations(MapStore& store, std::optional<MapId> map = {});

}  // namespace artslam::storage
