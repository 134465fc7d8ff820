#include "storage/records.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace {
constexpr std::array<EdgeType, 5> kStored{EdgeType::kOdometry, EdgeType::kLoop, EdgeType::kFloor, EdgeType::kGps,
                                          EdgeType::kImu};
}

bool storable(EdgeType type) { return std::find(kStored.begin(), kStored.end(), type) != kStored.end(); }

EdgeType parse_edge_type(std::string_view text) {
  for (const EdgeType t : kStored)
    if (text == to_string(t)) return t;
  throw StoreError("unknown edge type '" + std::string(text) + "'", StoreErrc::kInvalid);
}

std::string_view to_string(PlacementMethod m) {
  switch (m) {
    case PlacementMethod::kFirst: return "first";
    case PlacementMethod::kGps: return "gps";
    case PlacementMethod::kLidar: return "lidar";
  }
  return "?";
}

PlacementMethod parse_placement_method(std::string_view text) {
  for (const PlacementMethod m : {PlacementMethod::kFirst, PlacementMethod::kGps, PlacementMethod::kLidar})
    if (text == to_string(m)) return m;
  throw StoreError("unknown placement method '" + std::string(text) + "'", StoreErrc::kBadFile);
}

std::string_view to_string(MapOptimizationState s) {
  switch (s) {
    case MapOptimizationState::kPending: return "pending";
    case MapOptimizationState::kDone: return "done";
    case MapOptimizationState::kFailed: return "failed";
    case MapOptimizationState::kSkipped: return "skipped";
  }
  return "?";
}

MapOptimizationState parse_map_optimization_state(std::string_view text) {
  for (const auto s : {MapOptimizationState::kPending, MapOptimizationState::kDone, MapOptimizationState::kFailed,
                       MapOptimizationState::kSkipped})
    if (text == to_string(s)) return s;
  throw StoreError("unknown map optimisation state '" + std::string(text) + "'", StoreErrc::kBadFile);
}

EdgeRecord loop_edge(const LoopClosure& loop) {
  return relative_edge(EdgeType::kLoop, loop.from, loop.to, loop.relative, loop.information, loop.fitness);
}

Eigen::Isometry3d relative_pose(const EdgeRecord& edge) {
  try {
    return relative_measurement(edge);
  } catch (const std::invalid_argument& e) {
    throw StoreError(e.what(), StoreErrc::kInvalid);
  }
}

}  // namespace artslam::storage
