#pragma once
#include <vector>

#include "core/io/trajectory_io.hpp"
#include "core/util/geometry.hpp"

namespace artslam {

// Relative pose error between consecutive associated frames: how wrong each frame-to-frame motion is.
struct RpeResult {
  std::vector<double> trans_m;  // one per consecutive pair
  std::vector<double> rot_deg;
  double trans_rmse_m = 0, trans_mean_m = 0;
  double rot_rmse_deg = 0, rot_mean_deg = 0;
};

// gt and est are associated pose by pose (same size). Error of pair i: inv(gt_i⁻¹·gt_i+1)·(est_i⁻¹·est_i+1).
RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est);

}  // namespace artslam
