#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/graph/pose_graph.hpp"

namespace artslam {

// An edge of the pose graph with what it measured and how much it was trusted, as the back end put it in: what
// the map store keeps (storage's EdgeRecord is this type) so that a graph can be inspected and solved again
// without the front end. Measurements:
//   odometry, loop: the pose of `to` in the frame of `from`, 12 doubles (3×4 row-major); information 6×6
//                   [rotation, translation]; loops also their fitness
//   gps:            the antenna's ENU position (3) and the lever arm in the LiDAR frame (3); information 3×3,
//                   the fix's covariance inverted and divided by the GPS noise scale (GpsUsage::noise_scale)
//                   the graph ended with; its Gauss-Markov bias chain follows from the config and the stamps,
//                   its variance multipliers (3 more doubles, when the estimate moved them; else 1)
//   imu:            the LiDAR's orientation in ENU as a quaternion (x, y, z, w); information 3×3 diagonal
//                   (tilt, tilt, yaw) in the map frame
//   floor:          the plane (a, b, c, d) in the keyframe's frame and the floor plane node's id (5);
//                   information 4×4 diagonal
struct GraphEdge {
  EdgeKind kind = EdgeKind::kOdometry;
  std::uint64_t from = 0;
  std::optional<std::uint64_t> to;
  std::vector<double> measurement;
  Eigen::MatrixXd information;
  std::optional<double> fitness;
};

// A relative edge (odometry, loop): the pose of `to` in the frame of `from` as its 12 doubles.
GraphEdge relative_edge(EdgeKind kind, std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& relative,
                        const Matrix6d& information, std::optional<double> fitness = {});
// The pose a relative edge measured; std::invalid_argument for an edge that is not one.
Eigen::Isometry3d relative_measurement(const GraphEdge& edge);

}  // namespace artslam
