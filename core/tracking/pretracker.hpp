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
class PreTracker {
 public:
  PreTracker(const PretrackerConfig& config, const PrefilterConfig& prefilter, const RegistrationConfig& registration);

  // T_prev_curr, the motion from the previous scan to this one; nullopt for the first scan or when the
  // coarse match fails (the tracker then falls back to constant motion).
  std::optional<Eigen::Isometry3d> track(const Scan& raw);

 private:
  struct Scale {
    PrefilterConfig downsample;
    RegistrationConfig registration;
    std::unique_ptr<Registration> matcher;
  };
  Scale make_scale(double resolution) const;

  PretrackerConfig config_;
  PrefilterConfig prefilter_;
  RegistrationConfig registration_;
  Scale coarse_, fine_;
  PreparedCloudConstPtr previous_coarse_, previous_fine_;
  Eigen::Isometry3d last_motion_ = Eigen::Isometry3d::Identity();
};

}  // namespace artslam
