#pragma once
#include <cstddef>
#include <vector>

#include "core/io/trajectory_io.hpp"

namespace artslam {

// The KITTI odometry benchmark's relative error, as its devkit (evaluate_odometry.cpp) computes it:
// segments of 100, 200, ..., 800 m measured along the truth, starting every 10th frame; no alignment.
struct KittiSegment {
  std::size_t first = 0, last = 0;
  double length_m = 0;
  double t_err = 0;  // ‖translation of the segment's pose error‖ / length (a ratio)
  double r_err = 0;  // rotation angle of the segment's pose error / length, rad/m
};

struct KittiLengthStats {
  double length_m = 0;
  std::size_t segments = 0;
  double t_err_pct = 0;
  double r_err_deg_per_100m = 0;
};

struct KittiResult {
  std::vector<KittiSegment> segments;
  std::vector<KittiLengthStats> per_length;  // only lengths that had a segment
  std::vector<double> lengths_m;             // those lengths
  bool short_segments = false;               // no 100 m segment fits: 10, 20, ..., 80 m instead
  // Averages over all segments of all lengths (the devkit's sequence score). NaN if no segment fits.
  double t_err_pct = 0;
  double r_err_deg_per_100m = 0;  // the devkit's rad/m × 180/π × 100
};

// Cumulative distance along the trajectory's positions, from 0 at the first pose.
std::vector<double> distances_along(const Trajectory& trajectory);

// gt and est are associated pose by pose (same size). `short_segments`: 10, 20, ..., 80 m whatever the length
// (local drift, which the 100 m+ lengths average away); otherwise those only when no 100 m segment fits.
KittiResult compute_kitti_metric(const Trajectory& gt, const Trajectory& est, bool short_segments = false);

// The segments for given lengths and start step (exposed for tests).
std::vector<KittiSegment> kitti_segments(const Trajectory& gt, const Trajectory& est,
                                         const std::vector<double>& lengths_m, std::size_t step);

}  // namespace artslam
