#include "core/graph/graph_edge.hpp"

#include <stdexcept>
#include <string>

namespace artslam {

GraphEdge relative_edge(EdgeKind kind, std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& relative,
                        const Matrix6d& information, std::optional<double> fitness) {
  GraphEdge e{kind, from, to, {}, information, fitness};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) e.measurement.push_back(relative.matrix()(r, c));
  return e;
}

Eigen::Isometry3d relative_measurement(const GraphEdge& edge) {
  if (!edge.to || edge.measurement.size() != 12)
    throw std::invalid_argument("a " + std::string(to_string(edge.kind)) + " edge from keyframe " +
                                std::to_string(edge.from) + " is not a relative-pose edge");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = edge.measurement[static_cast<std::size_t>(r * 4 + c)];
  return pose;
}

}  // namespace artslam
