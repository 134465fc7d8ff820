#include "core/eval/evaluation.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace artslam {

namespace {

Trajectory pick(const Trajectory& t, const Association& pairs, bool gt_side) {
  Trajectory out;
  for (const auto& p : pairs) {
    const std::size_t i = gt_side ? p.gt : p.est;
    if (!t.stamps.empty()) out.stamps.push_back(t.stamps[i]);
    out.poses.push_back(t.poses[i]);
  }
  return out;
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string stamp_range(const Trajectory& t) {
  std::ostringstream s;
  s.precision(16);
  s << t.stamps.front() << ".." << t.stamps.back() << " s";
  return s.str();
}

}  // namespace

Evaluation evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& options) {
  Evaluation ev;
  ev.gt_name = options.gt_name;
  ev.est_name = options.est_name;
  ev.gt_poses = gt.size();
  ev.est_poses = est.size();
  ev.align = options.align;
  ev.max_dt = options.max_dt;
  // KITTI files carry no stamps: unless both sides have them, frame i can only mean frame i.
  ev.by_time = !gt.stamps.empty() && !est.stamps.empty();

  if (ev.by_time) {
    ev.association = associate_by_time(gt.stamps, est.stamps, options.max_dt);
    if (ev.association.size() < 2)
      throw std::runtime_error(
          "only " + std::to_string(ev.association.size()) + " of " + std::to_string(est.size()) +
          " poses of " + options.est_name + " (stamps " + stamp_range(est) + ") lie within " +
          num(options.max_dt) + " s of a pose of " + options.gt_name + " (stamps " + stamp_range(gt) +
          "); at least 2 must associate (check the clocks and the largest time difference allowed)");
    if (ev.association.size() < est.size())
      ev.warnings.push_back("associated " + std::to_string(ev.association.size()) + " of " +
                            std::to_string(est.size()) + " estimated poses (truth has " +
                            std::to_string(gt.size()) + ") within " + num(options.max_dt) + " s");
  } else {
    // As the devkit: a pose count that differs means a wrong or truncated file, not a shorter run.
    if (gt.size() != est.size())
      throw std::runtime_error(
          options.est_name + " has " + std::to_string(est.size()) + " poses but " + options.gt_name +
          " has " + std::to_string(gt.size()) +
          ": without timestamps on both sides poses pair by index, which would associate "
          "only the first " +
          std::to_string(std::min(gt.size(), est.size())) + "; the counts must agree");
    ev.association = associate_by_index(gt.size(), est.size());
    if (ev.association.size() < 2)
      throw std::runtime_error(options.gt_name + " and " + options.est_name + " hold " +
                               std::to_string(ev.association.size()) + " pose(s); at least 2 are needed");
  }

  ev.gt = pick(gt, ev.association, true);
  ev.est = pick(est, ev.association, false);
  ev.distance_m = distances_along(ev.gt);
  ev.ate = compute_ate(ev.gt, ev.est, options.align);
  ev.est_aligned = transform_trajectory(ev.est, ev.ate.transform);
  ev.kitti = compute_kitti_metric(ev.gt, ev.est);
  ev.kitti_short = compute_kitti_metric(ev.gt, ev.est, true);
  ev.rpe = compute_rpe(ev.gt, ev.est_aligned);
  return ev;
}

}  // namespace artslam
