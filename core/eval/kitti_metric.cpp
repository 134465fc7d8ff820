#include "core/eval/kitti_metric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace artslam {

namespace {

constexpr std::size_t kStep = 10;  // devkit: a first frame every 10 frames (every second at 10 Hz)
const std::vector<double> kLengths = {100, 200, 300, 400, 500, 600, 700, 800};
const std::vector<double> kShortLengths = {10, 20, 30, 40, 50, 60, 70, 80};

// The devkit's angle: from the trace, clamped (tiny rounding can push it past ±1).
double rotation_error(const Eigen::Isometry3d& e) {
  const double d = 0.5 * (e.linear().trace() - 1.0);
  return std::acos(std::max(std::min(d, 1.0), -1.0));
}

// The devkit's lastFrameFromSegmentLength: the first frame strictly farther than `length` along the
// path; npos if the trajectory ends before.
std::size_t last_frame(const std::vector<double>& dist, std::size_t first, double length) {
  for (std::size_t i = first; i < dist.size(); ++i)
    if (dist[i] > dist[first] + length) return i;
  return std::string::npos;
}

}  // namespace

std::vector<double> distances_along(const Trajectory& trajectory) {
  std::vector<double> dist;
  dist.reserve(trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i)
    dist.push_back(
        i == 0 ? 0.0
               : dist.back() +
                     (trajectory.poses[i].translation() - trajectory.poses[i - 1].translation()).norm());
  return dist;
}

std::vector<KittiSegment> kitti_segments(const Trajectory& gt, const Trajectory& est,
                                         const std::vector<double>& lengths_m, std::size_t step) {
  if (gt.size() != est.size())
    throw std::invalid_argument("KITTI metric: " + std::to_string(gt.size()) + " true poses but " +
                                std::to_string(est.size()) + " estimated");
  const auto dist = distances_along(gt);
  std::vector<KittiSegment> segments;
  for (std::size_t first = 0; first < gt.size(); first += step) {
    for (double length : lengths_m) {
      const std::size_t last = last_frame(dist, first, length);
      if (last == std::string::npos) continue;
      const Eigen::Isometry3d delta_gt = gt.poses[first].inverse() * gt.poses[last];
      const Eigen::Isometry3d delta_est = est.poses[first].inverse() * est.poses[last];
      // The devkit takes inv(delta_est)·delta_gt; its inverse has the same translation norm and angle.
      const Eigen::Isometry3d error = delta_gt.inverse() * delta_est;
      segments.push_back(
          {first, last, length, error.translation().norm() / length, rotation_error(error) / length});
    }
  }
  return segments;
}

KittiResult compute_kitti_metric(const Trajectory& gt, const Trajectory& est, bool short_segments) {
  KittiResult r;
  if (!short_segments) r.segments = kitti_segments(gt, est, kLengths, kStep);
  if (r.segments.empty()) {
    // Short runs (a quick test drive) would get no score at all; shorter segments still show drift.
    r.short_segments = true;
    r.segments = kitti_segments(gt, est, kShortLengths, kStep);
  }
  constexpr double kDegPer100m = 180.0 / std::numbers::pi * 100.0;
  if (r.segments.empty()) {
    r.t_err_pct = r.r_err_deg_per_100m = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  double t_sum = 0, r_sum = 0;
  for (const auto& s : r.segments) {
    t_sum += s.t_err;
    r_sum += s.r_err;
  }
  const double n = static_cast<double>(r.segments.size());
  r.t_err_pct = 100.0 * t_sum / n;
  r.r_err_deg_per_100m = kDegPer100m * r_sum / n;

  for (double length : r.short_segments ? kShortLengths : kLengths) {
    KittiLengthStats l{length, 0, 0, 0};
    for (const auto& s : r.segments) {
      if (s.length_m != length) continue;
      ++l.segments;
      l.t_err_pct += s.t_err;
      l.r_err_deg_per_100m += s.r_err;
    }
    if (l.segments == 0) continue;
    l.t_err_pct *= 100.0 / static_cast<double>(l.segments);
    l.r_err_deg_per_100m *= kDegPer100m / static_cast<double>(l.segments);
    r.per_length.push_back(l);
    r.lengths_m.push_back(length);
  }
  return r;
}

}  // namespace artslam
