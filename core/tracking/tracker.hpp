#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <optional>

#include "core/config/slam_config.hpp"
#include "core/registration/registration.hpp"
#include "core/tracking/frame_pose.hpp"
#include "core/types/keyframe.hpp"
#include "core/types/scan.hpp"

namespace artslam {

// The keyframe tracker (paper §II-D): each filtered scan is matched against the current keyframe, not
// chained scan to scan; the guess comes from the pre-tracker (or external odometry), else from constant
// motion. A scan that moved, turned or aged enough becomes the next keyframe. With a trusted guess, scans
// that cannot become keyframes are not matched at all (paper: skipping).
class Tracker {
 public:
  struct Output {
    FramePose frame;
    KeyframeConstPtr keyframe;  // set when this scan became a keyframe
  };

  Tracker(const TrackerConfig& tracker, const RegistrationConfig& registration);

  // `motion` is the guessed motion from the previous scan to this one (T_prev_curr), if any source
  // gave one; `trusted` marks a guess good enough to skip matching (pre-tracker, external odometry).
  // `prepared` is the scan made ready for registration, if a parallel stage already did it. `may_start` false:
  // the scan must not become the first keyframe (its cloud could not be deskewed); the next usable one will.
  Output track(const Scan& filtered, const std::optional<Eigen::Isometry3d>& motion, bool trusted,
               PreparedCloudConstPtr prepared = nullptr, bool may_start = true);

  // The motion from the previous scan to the next one that track() will assume: `motion` when given and
  // plausible, else constant motion (the last one tracked). Deskewing moves the points along it.
  Eigen::Isometry3d motion_guess(const std::optional<Eigen::Isometry3d>& motion) const;
  // The pose (odometry frame) that registering this scan against the current keyframe finds, from track()'s
  // guess, changing nothing (deskewing refines its motion with it); nullopt without a keyframe, or when track()
  // would not trust the match.
  std::optional<Eigen::Isometry3d> matched_pose(const PreparedCloud& scan, const std::optional<Eigen::Isometry3d>& motion) const;

  // What the tracker carries from one scan to the next, so a run can stop and resume (storage's session
  // recorder saves it): the keyframe's cloud is the match target, prepared again on restore.
  struct State {
    bool started = false;
    Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();
    double accum_distance = 0.0;
    std::uint64_t next_keyframe_id = 0;
    KeyframeConstPtr keyframe;  // null before the first keyframe
  };
  State state() const;
  void restore(const State& state);

 private:
  bool plausible(const std::optional<Eigen::Isometry3d>& motion) const;
  Output degrade(FramePose frame, const Eigen::Isometry3d& predicted, const std::string& why);
  KeyframeConstPtr make_keyframe(const Scan& scan, const Eigen::Isometry3d& pose, PreparedCloudConstPtr prepared,
                                std::optional<Matrix6d> odom_information);

  TrackerConfig config_;
  RegistrationConfig registration_config_;
  std::unique_ptr<Registration> registration_;

  bool started_ = false;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();  // constant-motion model
  double accum_distance_ = 0.0;

  KeyframeConstPtr keyframe_;
  PreparedCloudConstPtr keyframe_target_;
  std::uint64_t next_keyframe_id_ = 0;
};

}  // namespace artslam
