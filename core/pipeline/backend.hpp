#pragma once
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/graph/pose_graph.hpp"
#include "core/loop/loop_detector.hpp"
#include "core/types/keyframe.hpp"

namespace artslam {

// The back end as far as it goes today (issue 5 adds floor, GPS and IMU constraints): keyframes become
// pose-graph nodes chained by odometry edges; each new keyframe is searched for loops against the current
// estimate; the graph is optimised on every loop and every optimize_every_keyframes keyframes.
class BackEnd {
 public:
  explicit BackEnd(const SlamConfig& config);

  void add(const KeyframeConstPtr& keyframe);
  void finish();  // the final optimisation

  Eigen::Isometry3d pose(std::uint64_t keyframe_id) const { return graph_.pose(keyframe_id); }
  const std::vector<LoopClosure>& loops() const { return loops_; }
  const std::vector<double>& loop_ms() const { return loop_ms_; }    // per keyframe searched
  const std::vector<double>& graph_ms() const { return graph_ms_; }  // per optimisation
  std::size_t floor_edges() const { return floor_edges_; }
  std::size_t floor_planes() const { return graph_.planes(); }  // slope segments

 private:
  void optimize();
  void add_floor_edge(const Keyframe& kf);

  SlamConfig config_;
  PoseGraph graph_;
  LoopDetector loop_detector_;
  std::vector<KeyframeConstPtr> keyframes_;
  std::vector<LoopClosure> loops_;
  std::vector<double> loop_ms_, graph_ms_;
  std::size_t since_optimization_ = 0;
  std::optional<std::uint64_t> floor_plane_;  // the current floor plane (slope segment) node
  std::size_t floor_edges_ = 0;
};

}  // namespace artslam
