#include "storage/records.hpp"

#include <array>
#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace {
constexpr std::array<std::string_view, 6> kEdgeNames{"odometry", "loop", "floor", "gps", "imu", "prior"};
}

std::string_view to_string(EdgeType type) { return kEdgeNames[static_cast<std::size_t>(type)]; }

EdgeType parse_edge_type(std::string_view text) {
  for (std::size_t i = 0; i < kEdgeNames.size(); ++i)
    if (text == kEdgeNames[i]) return static_cast<EdgeType>(i);
  throw StoreError("unknown edge type '" + std::string(text) + "'", StoreErrc::kInvalid);
}

EdgeRecord relative_edge(EdgeType type, std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& relative,
                         const Matrix6d& information, std::optional<double> fitness) {
  EdgeRecord e;
  e.type = type;
  e.from = from;
  e.to = to;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) e.measurement.push_back(relative.matrix()(r, c));
  e.information = information;
  e.fitness = fitness;
  return e;
}

EdgeRecord loop_edge(const LoopClosure& loop) {
  return relative_edge(EdgeType::kLoop, loop.from, loop.to, loop.relative, loop.information, loop.fitness);
}

Eigen::Isometry3d relative_pose(const EdgeRecord& edge) {
  if (!edge.to || edge.measurement.size() != 12)
    throw StoreError("a " + std::string(to_string(edge.type)) + " edge from keyframe " + std::to_string(edge.from) +
                         " is not a relative-pose edge",
                     StoreErrc::kInvalid);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = edge.measurement[static_cast<std::size_t>(r * 4 + c)];
  return pose;
}

}  // namespace artslam::storage
