#pragma once
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/dispatch/executor.hpp"
#include "core/dispatch/notifier.hpp"
#include "core/dispatch/stage.hpp"
#include "core/filter/deskew.hpp"
#include "core/tracking/frame_pose.hpp"
#include "core/tracking/pretracker.hpp"
#include "core/tracking/tracker.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/scan.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

// The front end of paper Fig. 1, wired with register-and-dispatch (§II-B):
//   scan ─► prefilter (parallel) ─┐
//        └► pretracker ──guess────┴► [deskew] tracker (in scan order) ─► frames
//   IMU ─► (deskew only) ─────────┘                                  └► floor detector ─► keyframes (with floor)
// Its stages run on the executor it is given (core/pipeline/pipeline.hpp gives the whole pipeline's):
// threaded, the modules run concurrently; sequential, the same wiring runs on the calling thread and is
// bit-identical from run to run.
//
// Deskew (prefilter.deskew, core/filter/deskew.hpp, docs/frontend.md): a filtered scan whose points carry times is
// moved to its stamp in the tracker's stage, just before registration, along the motion measured between the
// middles of the last sweeps (at first the tracker's guess), with the IMU's gyro and accelerometer when the
// samples known by then cover the sweep. The first scan has no motion to deskew by: it does not become the first
// keyframe (the second one does, matched onto it), so that no keyframe keeps a skewed cloud.
class FrontEnd {
 public:
  FrontEnd(const SlamConfig& config, Executor& executor,
           const Eigen::Isometry3d& T_lidar_imu = Eigen::Isometry3d::Identity());
  ~FrontEnd();

  // Scans must arrive in order with consecutive seqs (the first seq is free). Threaded: returns once
  // queued (blocking when the input queues are full). Throws std::invalid_argument on a gap. The executor's
  // run_until_idle() processes what was pushed (sequential mode does the work there).
  void push(ScanConstPtr scan);
  // The IMU, in stamp order, for deskewing: a scan uses the samples known when it reaches the tracker,
  // so the IMU must come before the scans it covers for runs to be repeatable (the offline run gives it first).
  void add_imu(const std::vector<ImuSample>& samples);
  // Core time of each deskew (ms), in scan order; read when idle.
  std::vector<double> deskew_ms() const;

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
    bool deskew = false;             // its points carry times to deskew by
  };
  struct Joined {
    Filtered filtered;
    std::optional<Eigen::Isometry3d> motion;
    // Deskew: seconds since the previous scan's stamp (0 for the first), the IMU samples around the sweep.
    double dt = 0;
    bool first = false;  // the first scan the tracker gets (not resumed): no motion to deskew it by
    std::vector<ImuSample> imu;
  };
  Filtered filter(const Scan& raw) const;
  void on_filtered(Filtered filtered);
  void on_motion(std::uint64_t seq, std::optional<Eigen::Isometry3d> motion);
  void release_in_order();  // needs join_mutex_
  std::vector<ImuSample> imu_around(const Scan& scan);  // needs join_mutex_; drops the samples no later scan needs
  void drop_imu_before(double t);  // needs join_mutex_; keeps the last sample at or before t
  Tracker::Output track_deskewed(const Joined& in);  // the tracker stage's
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
  std::optional<double> last_released_stamp_;  // of the scan last handed to the tracker
  std::deque<ImuSample> imu_;  // samples not yet behind every scan
  double imu_until_ = -std::numeric_limits<double>::infinity();
  Eigen::Isometry3d T_lidar_imu_;

  // The tracker stage's: the pose (odometry frame) and time of the last three matched sweeps' middles (consecutive
  // scans), and the time each deskew took.
  struct Middle {
    std::uint64_t seq;
    Eigen::Isometry3d pose;
    double time;
  };
  std::deque<Middle> middles_;
  std::optional<Filtered> deferred_;  // a first scan kept from being the first keyframe (skewed), for the second
  struct FirstPair {
    Eigen::Isometry3d motion;  // first to second
    SweepMotion second;        // the second scan's sweep along it
  };
  std::optional<FirstPair> first_pair(const Scan& first, const Scan& second, const Joined& in) const;
  SweepTwist twist_through(const Middle* a, const Middle& b, const Middle& c, double stamp,
                           const std::vector<ImuSample>& imu) const;
  std::vector<double> deskew_ms_;

  Stage<Keyframe> floor_stage_;
  Stage<Joined> tracker_stage_;
  Stage<Scan> prefilter_stage_;
  Stage<Scan> pretracker_stage_;
};

}  // namespace artslam
