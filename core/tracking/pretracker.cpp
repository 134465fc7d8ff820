#include "core/tracking/pretracker.hpp"

#include <algorithm>

#include "core/filter/prefilter.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {
constexpr std::size_t kMinPoints = 30;
}

PreTracker::Scale PreTracker::make_scale(double resolution) const {
  Scale s;
  s.downsample = prefilter_;
  s.downsample.downsample_method = DownsampleMethod::kVoxelGrid;
  s.downsample.downsample_resolution = resolution;
  s.downsample.outlier_removal_method = OutlierRemovalMethod::kNone;  // coarse voxels average noise away
  s.registration = registration_;
  s.registration.method = RegistrationMethod::kGicp;
  s.registration.max_iterations = config_.max_iterations;
  // Correspondences must reach across a whole coarse voxel and a scan's worth of motion.
  s.registration.max_correspondence_distance = std::max(registration_.max_correspondence_distance, 2.0 * resolution);
  s.matcher = make_registration(s.registration);
  return s;
}

PreTracker::PreTracker(const PretrackerConfig& config, const PrefilterConfig& prefilter,
                       const RegistrationConfig& registration)
    : config_(config), prefilter_(prefilter), registration_(registration) {
  coarse_ = make_scale(config_.coarse_resolution);
  fine_ = make_scale(config_.fine_resolution);
}

std::optional<Eigen::Isometry3d> PreTracker::track(const Scan& raw) {
  if (!raw.cloud) return std::nullopt;
  const bool two_scales = raw.cloud->size() < static_cast<std::size_t>(config_.large_cloud_points);
  auto match = [&](Scale& scale, PreparedCloudConstPtr& previous,
                   const Eigen::Isometry3d& guess) -> std::optional<Eigen::Isometry3d> {
    PointCloudConstPtr reduced = prefilter(*raw.cloud, scale.downsample);
    if (reduced->size() < kMinPoints) {
      previous.reset();
      return std::nullopt;
    }
    auto current = prepare_cloud(reduced, scale.registration);
    std::optional<Eigen::Isometry3d> motion;
    if (previous) {
      // Registration gives T_prev_curr: current points into the previous scan's frame.
      const RegistrationResult r = scale.matcher->align(*previous, *current, guess);
      if (r.converged && is_finite(r.transform)) motion = r.transform;
    }
    previous = std::move(current);
    return motion;
  };
  std::optional<Eigen::Isometry3d> motion = match(coarse_, previous_coarse_, last_motion_);
  if (two_scales) {
    const auto fine = match(fine_, previous_fine_, motion.value_or(last_motion_));
    if (fine) motion = fine;
  } else {
    previous_fine_.reset();
  }
  if (motion) last_motion_ = *motion;
  return motion;
}

}  // namespace artslam
