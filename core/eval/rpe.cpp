#include "core/eval/rpe.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/eval/error_stats.hpp"

namespace artslam {

RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est) {
  if (gt.size() != est.size())
    throw std::invalid_argument("RPE: " + std::to_string(gt.size()) + " true poses but " +
                                std::to_string(est.size()) + " estimated");
  RpeResult r;
  for (std::size_t i = 0; i + 1 < gt.size(); ++i) {
    const Eigen::Isometry3d delta_gt = gt.poses[i].inverse() * gt.poses[i + 1];
    const Eigen::Isometry3d delta_est = est.poses[i].inverse() * est.poses[i + 1];
    const Eigen::Isometry3d error = delta_gt.inverse() * delta_est;
    r.trans_m.push_back(error.translation().norm());
    r.rot_deg.push_back(rotation_angle(error.linear()) * 180.0 / std::numbers::pi);
  }
  const auto t = error_stats(r.trans_m);
  const auto a = error_stats(r.rot_deg);
  r.trans_rmse_m = t.rmse;
  r.trans_mean_m = t.mean;
  r.rot_rmse_deg = a.rmse;
  r.rot_mean_deg = a.mean;
  return r;
}

}  // namespace artslam
