#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/dispatch/executor.hpp"
#include "core/dispatch/notifier.hpp"
#include "core/dispatch/stage.hpp"
#include "core/tracking/frame_pose.hpp"
#include "core/tracking/pretracker.hpp"
#include "core/tracking/tracker.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/scan.hpp"

namespace artslam {

// The front end of paper Fig. 1, wired with register-and-dispatch (§II-B):
//   scan ─► prefilter (parallel) ─┐
//        └► pretracker ──guess────┴► tracker (in scan order) ─► frames
//                                                            └► floor detector ─► keyframes (with their floor)
// Its stages run on the executor it is given (core/pipeline/pipeline.hpp gives the whole pipeline's):
// threaded, the modules run concurrently; sequential, the same wiring runs on the calling thread and is
// bit-identical from run to run.
class FrontEnd {
 public:
  FrontEnd(const SlamConfig& config, Executor& executor);
  ~FrontEnd();

  // Scans must arrive in order with consecutive seqs (the first seq is free). Threaded: returns once
  // queued (blocking when the input queues are full). Throws std::invalid_argument on a gap. The executor's
  // run_until_idle() processes what was pushed (sequential mode does the work there).
  void push(ScanConstPtr scan);

  // Stop and resume (storage's session recorder): the state after the last scan processed — call when idle —
  // and, on a new front end before its first push, the restore of that state with the last scan's raw copy.
  struct State {
    Tracker::State tracker;
    PreTracker::State pretracker;
    std::optional<std::uint64_t> next_seq;  // the scan expected next
  };
  State state() const;
  void restore(const State& state, const Scan* previous_raw);

  Notifier<FramePose> frames;     // one per scan, in scan order
  Notifier<Keyframe> keyframes;   // in order, each with the floor found in it (when floor detection is on)

 private:
  struct Filtered {
    ScanConstPtr scan;
    PreparedCloudConstPtr prepared;  // when the tracker will match every scan
  };
  struct Joined {
    Filtered filtered;
    std::optional<Eigen::Isometry3d> motion;
  };
  void on_filtered(Filtered filtered);
  void on_motion(std::uint64_t seq, std::optional<Eigen::Isometry3d> motion);
  void release_in_order();  // needs join_mutex_
  bool trusted_guess() const;     // the pre-tracker's guess may let the tracker skip scans
  bool match_every_scan() const;  // the tracker will register every scan
  ScanConstPtr corrected(ScanConstPtr scan) const;  // the vertical-angle correction, when configured

  SlamConfig config_;
  Executor& executor_;
  Tracker tracker_;
  PreTracker pretracker_;

  mutable std::mutex join_mutex_;
  std::map<std::uint64_t, Filtered> filtered_;
  std::map<std::uint64_t, std::optional<Eigen::Isometry3d>> motions_;
  std::uint64_t next_release_ = 0;
  std::optional<std::uint64_t> next_push_;

  Stage<Keyframe> floor_stage_;
  Stage<Joined> tracker_stage_;
  Stage<Scan> prefilter_stage_;
  Stage<Scan> pretracker_stage_;
};

}  // namespace artslam
