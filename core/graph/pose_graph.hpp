#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

struct GraphSummary {
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  double ms = 0;
  bool converged = false;
};

// A pose graph over SE(3) keyframe nodes (paper §II-H), solved with Ceres in place of g2o: each node a
// translation and a unit quaternion (EigenQuaternionManifold), relative-pose edges weighted by their
// information matrices ([rotation, translation] order, as registration gives them), optionally robust.
// Further constraint kinds (floor, GPS, IMU) are added by the back end in issue 5.
class PoseGraph {
 public:
  PoseGraph();
  ~PoseGraph();

  void add_node(std::uint64_t id, const Eigen::Isometry3d& initial);
  // Holds a node still: the gauge (the first node, when no absolute constraint fixes the map).
  void set_fixed(std::uint64_t id, bool fixed = true);
  // `measurement` is the pose of `to` in the frame of `from`.
  void add_relative(std::uint64_t from, std::uint64_t to, const Eigen::Isometry3d& measurement,
                    const Matrix6d& information, RobustKernel kernel = RobustKernel::kNone, double width = 1.0);

  // An absolute position measured at `lever_arm` (in the node's frame, e.g. the GPS antenna's offset from
  // the LiDAR) of node `id`: GPS in the map's ENU frame. `covariance` in m².
  void add_position_prior(std::uint64_t id, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance,
                          const Eigen::Vector3d& lever_arm = Eigen::Vector3d::Zero(),
                          RobustKernel kernel = RobustKernel::kNone, double width = 1.0);

  GraphSummary optimize(int max_iterations);
  Eigen::Isometry3d pose(std::uint64_t id) const;
  std::size_t nodes() const;
  std::size_t edges() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace artslam
