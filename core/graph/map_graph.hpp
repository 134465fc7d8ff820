#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/graph/graph_edge.hpp"
#include "core/graph/pose_graph.hpp"

namespace artslam {

// A keyframe of a map's session where the map has it now.
struct MapGraphKeyframe {
  std::uint64_t id = 0;  // index in its session
  double stamp = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // map frame
};

// One session of a map as the store keeps it: its keyframes and every edge its back end made, with the config
// it ran with (kernels, the GPS bias chain, the INS mounting-error prior).
struct MapGraphSession {
  std::int64_t id = 0;
  SlamConfig config;
  std::vector<MapGraphKeyframe> keyframes;  // in id order
  std::vector<GraphEdge> edges;
};

// A loop between keyframes of two sessions: `keyframe` of `session` in the frame of `map_keyframe` of
// `map_session`.
struct MapGraphLink {
  std::int64_t session = 0;
  std::uint64_t keyframe = 0;
  std::int64_t map_session = 0;
  std::uint64_t map_keyframe = 0;
  Eigen::Isometry3d relative = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Identity();
};

// A keyframe the map-level optimisation moved, at its new pose.
struct MapGraphPose {
  std::int64_t session = 0;
  std::uint64_t keyframe = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct MapGraphResult {
  std::vector<MapGraphPose> poses;  // every free keyframe, by session then id
  GraphSummary summary;
  std::size_t sessions = 0;        // sessions with a free keyframe
  std::size_t free_keyframes = 0;  // optimised
  std::size_t fixed_keyframes = 0; // held where they are: the window's border
  std::size_t edges = 0;
  double max_shift = 0.0;          // m, the largest move of a keyframe
};

// The map-level pose graph (issue 17): the graphs of a map's sessions joined by their cross-session loops and
// solved together when a session joins, so earlier sessions are refined by what later ones saw. Each session's
// edges go in as its back end made them (core/graph/graph_edge.hpp): odometry; loops under its loop kernel; GPS
// priors with the weight the session's noise estimate left them and its bias chain; INS orientation priors with
// a mounting-error node per session; floor planes per session.
//
// Bounded cost: only a window is optimised, the joining session's keyframes and those of other sessions within
// config.window_radius of one of them, at most config.max_free_keyframes (nearest first); keyframes joined to the
// window by an edge are held fixed where they are (its border), the rest of the map is not in the problem. The
// cost so follows what the joining session overlaps, not the map's size. Without GPS and without a border the
// gauge is the first keyframe of the map's earliest session.
MapGraphResult optimize_map_graph(const std::vector<MapGraphSession>& sessions, const std::vector<MapGraphLink>& links,
                                  std::int64_t joining, const MapGraphConfig& config, int max_iterations);

}  // namespace artslam
