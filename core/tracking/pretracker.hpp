#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <optional>

#include "core/config/slam_config.hpp"
#include "core/registration/registration.hpp"
#include "core/types/scan.hpp"

namespace artslam {

// The pre-tracker (paper §II-E): runs beside the pre-filter on the raw scan, heavily downsampled
// (< 10 % of the points), matched scan to scan against the previous one; raw scans smaller than
// large_cloud_points get a second, finer scale. Its motion is the tracker's initial guess.
// Without a motion history (the first pair, or after a failed match) the guess is only the last
// known motion, possibly none at all; the coarse match is then also tried after a wider first step
// (startup_resolution) and the better-fitting of the two results is kept.
class PreTracker {
 public:
  PreTracker(const PretrackerConfig& config, const PrefilterConfig& prefilter, const RegistrationConfig& registration);

  // T_prev_curr, the motion from the previous scan to this one; nullopt for the first scan or when the
  // coarse match fails (the tracker then falls back to constant motion).
  std::optional<Eigen::Isometry3d> track(const Scan& raw);

  // What carries over between scans, for stopping and resuming a run: the last motion, and the previous raw
  // scan (its downsampled clouds are rebuilt from it on restore, exactly as track() left them).
  struct State {
    Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();
    bool have_history = false;
  };
  State state() const { return State{last_motion_, have_history_}; }
  void restore(const State& state, const Scan* previous_raw);

 private:
  struct Scale {
    PrefilterConfig downsample;
    RegistrationConfig registration;
    std::unique_ptr<Registration> matcher;
  };
  Scale make_scale(double resolution) const;
  PreparedCloudConstPtr reduce(const Scale& scale, const PointCloud& raw) const;  // null: too few points
  // The coarse match of `current` onto the previous coarse cloud, from `guess`, and, without a
  // motion history, also from the wide start-up step's result; nullopt if no attempt converged.
  std::optional<Eigen::Isometry3d> match_coarse(const PreparedCloud& current, const Eigen::Isometry3d& guess) const;

  PretrackerConfig config_;
  PrefilterConfig prefilter_;
  RegistrationConfig registration_;
  Scale coarse_, fine_, startup_;
  PreparedCloudConstPtr previous_coarse_, previous_fine_;
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();
  bool have_history_ = false;  // last_motion_ is the previous pair's matched motion
};

// How well `result` explains the source: the mean over all source points of the squared pair distance,
// an unpaired point counting as max_distance² (a truncated least-squares cost, m²). Unlike the fitness,
// which averages over the pairs only, it compares results that pair different numbers of points.
double truncated_cost(const RegistrationResult& result, std::size_t source_points, double max_distance);

}  // namespace artslam
