#pragma once
#include <functional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/dispatch/stage_stats.hpp"
#include "core/geo/gps_screen.hpp"
#include "core/io/dataset.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/tracking/frame_pose.hpp"
#include "core/types/keyframe.hpp"
#include "core/pipeline/backend.hpp"

namespace artslam {

// What one pass of the pipeline over a dataset produced.
struct OfflineRun {
  std::vector<FramePose> frames;  // one per scan, in order; poses optimised by the back end, map frame
  std::vector<FramePose> odometry;  // the same, as the front end gave them
  std::vector<KeyframeConstPtr> keyframes;
  std::vector<FloorCoeffs> floors;
  std::vector<LoopClosure> loops;
  std::vector<StageStats> stages;  // the pipeline's stages (core/pipeline/pipeline.hpp), then "loop" and "graph"
  double frontend_stall_ms = 0;    // time the tracker spent handing keyframes to the back end
  std::size_t dropped_nonfinite = 0;  // points dropped while reading
  // Scans that could not be read (the run goes on: each enters as an empty scan, so its frame is degraded).
  std::vector<std::pair<std::uint64_t, std::string>> unreadable;
  double processing_s = 0;            // first scan read to last pose
  double processing_cpu_s = 0;        // CPU time of the process meanwhile (all threads)
  double peak_rss_mb = 0;

  // GPS: what screening rejected (with reasons) and how the back end used the rest. The map frame is ENU at
  // `enu`'s origin when GPS placed the map, else the first keyframe's frame.
  GpsScreenStats gps_screen;
  std::vector<std::string> gps_warnings;
  GpsUsage gps_usage;
  std::optional<EnuFrame> enu;
  std::map<EdgeKind, Chi2> chi2;  // per edge kind after the final optimisation

  // In a map of earlier sessions (OfflineMap): whether and how the drive was placed in it. An unplaced drive
  // is in its own frame (or GPS's, when the map is georeferenced).
  bool placed = true;
  std::optional<SessionPlacement> placement;

  Trajectory trajectory() const;           // every scan, frame 0 = identity, with stamps
  Trajectory map_trajectory() const;       // every scan in the map frame
  Trajectory keyframe_trajectory() const;  // the keyframes, frame 0 = identity, optimised
  Eigen::Isometry3d T_map_first() const;   // the first scan's pose in the map frame
  std::vector<Eigen::Isometry3d> keyframe_poses;  // optimised, by keyframe index, map frame
};

// The map a drive joins: its origin (set by an earlier session's GPS) and its earlier sessions' keyframes.
struct OfflineMap {
  std::optional<GeoPoint> origin;
  PriorMapConstPtr prior;
};

// Feeds the dataset into the pipeline (core/pipeline/pipeline.hpp), GPS and IMU first, then scan by scan
// (threaded unless config.run.threaded is false), and gathers what it made. progress(done, total) is called
// from the calling thread.
OfflineRun run_offline(const Dataset& dataset, const SlamConfig& config,
                       const std::function<void(std::size_t, std::size_t)>& progress = {}, const OfflineMap& map = {});

// Adds a run's keyframes, at their optimised poses, to a map as session `session`; the map is georeferenced once
// a run placed on the Earth joins it.
void add_to_map(PriorMap& map, const OfflineRun& run, std::int64_t session);

}  // namespace artslam
