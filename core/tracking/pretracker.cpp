#include "core/tracking/pretracker.hpp"

#include <algorithm>
#include <limits>

#include "core/filter/prefilter.hpp"
#include "core/filter/voxel_grid.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

namespace {
constexpr std::size_t kMinPoints = 30;
}

double truncated_cost(const RegistrationResult& result, std::size_t source_points, double max_distance) {
  if (source_points == 0 || !(result.fitness < std::numeric_limits<double>::infinity()))
    return std::numeric_limits<double>::infinity();
  const double paired = static_cast<double>(std::min(result.correspondences, source_points));
  const double unpaired = static_cast<double>(source_points) - paired;
  return (result.fitness * paired + unpaired * max_distance * max_distance) / static_cast<double>(source_points);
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
  if (config_.startup_resolution > 0) startup_ = make_scale(config_.startup_resolution);
}

std::optional<Eigen::Isometry3d> PreTracker::match_coarse(const PreparedCloud& current,
                                                          const Eigen::Isometry3d& guess) const {
  const double reach = coarse_.registration.max_correspondence_distance;
  std::optional<Eigen::Isometry3d> best;
  double best_cost = std::numeric_limits<double>::infinity();
  auto attempt = [&](const Eigen::Isometry3d& from) {
    const RegistrationResult r = coarse_.matcher->align(*previous_coarse_, current, from);
    if (!r.converged || !is_finite(r.transform)) return;
    const double cost = truncated_cost(r, current.size(), reach);
    if (!best || cost < best_cost) best = r.transform, best_cost = cost;
  };
  attempt(guess);
  if (have_history_ || !startup_.matcher) return best;
  // Without a history the guess may be far off (a standstill guess for a car already moving): a
  // wider step (voxels and pair distance startup_resolution / 2·startup_resolution) has a larger basin;
  // the coarse scale then refines its answer, and the two coarse results compete on one cost. The
  // start-up clouds come from the coarse ones, so no scan is downsampled twice.
  auto wide = [&](const PreparedCloud& cloud) {
    return prepare_cloud(std::make_shared<PointCloud>(voxel_grid(*cloud.cloud(), config_.startup_resolution)),
                         startup_.registration);
  };
  const auto target = wide(*previous_coarse_), source = wide(current);
  if (target->size() < kMinPoints || source->size() < kMinPoints) return best;
  const RegistrationResult step = startup_.matcher->align(*target, *source, guess);
  if (step.converged && is_finite(step.transform)) attempt(step.transform);
  return best;
}

PreparedCloudConstPtr PreTracker::reduce(const Scale& scale, const PointCloud& raw) const {
  PointCloudConstPtr reduced = prefilter(raw, scale.downsample);
  if (reduced->size() < kMinPoints) return nullptr;
  return prepare_cloud(reduced, scale.registration);
}

void PreTracker::restore(const State& state, const Scan* previous_raw) {
  last_motion_ = state.last_motion;
  have_history_ = state.have_history;
  previous_coarse_.reset();
  previous_fine_.reset();
  if (!previous_raw || !previous_raw->cloud) return;
  previous_coarse_ = reduce(coarse_, *previous_raw->cloud);
  if (previous_raw->cloud->size() < static_cast<std::size_t>(config_.large_cloud_points))
    previous_fine_ = reduce(fine_, *previous_raw->cloud);
}

std::optional<Eigen::Isometry3d> PreTracker::track(const Scan& raw) {
  if (!raw.cloud) return std::nullopt;
  const bool two_scales = raw.cloud->size() < static_cast<std::size_t>(config_.large_cloud_points);
  auto reduce = [&](Scale& scale, PreparedCloudConstPtr& previous) -> PreparedCloudConstPtr {
    auto reduced = this->reduce(scale, *raw.cloud);
    if (!reduced) previous.reset();
    return reduced;
  };

  std::optional<Eigen::Isometry3d> motion;
  // Registration gives T_prev_curr: current points into the previous scan's frame.
  if (auto current = reduce(coarse_, previous_coarse_)) {
    if (previous_coarse_) motion = match_coarse(*current, last_motion_);
    previous_coarse_ = std::move(current);
  }
  if (two_scales) {
    if (auto current = reduce(fine_, previous_fine_)) {
      if (previous_fine_) {
        const RegistrationResult r = fine_.matcher->align(*previous_fine_, *current, motion.value_or(last_motion_));
        if (r.converged && is_finite(r.transform)) motion = r.transform;
      }
      previous_fine_ = std::move(current);
    }
  } else {
    previous_fine_.reset();
  }
  if (motion) last_motion_ = *motion;
  have_history_ = motion.has_value();
  return motion;
}

}  // namespace artslam
