#include "core/graph/graph_edge.hpp"

namespace artslam {

GraphEdge relative_edge(EdgeKind kind, std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& relative,
                        const Matrix6d& information, std::optional<double> fitness) {
  GraphEdge e{kind, from, to, {}, information, fitness};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) e.measurement.push_back(relative.matrix()(r, c));
  return e;
}

}  // namespace artslam
