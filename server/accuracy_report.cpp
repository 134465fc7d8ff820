#include "server/accuracy_report.hpp"

#include "api/errors.hpp"
#include "core/eval/report.hpp"

namespace artslam::server {

Evaluation evaluate_session(const Trajectory& truth, const std::vector<FramePose>& frames, const std::string& session) {
  Trajectory estimate;
  for (const auto& f : frames) estimate.poses.push_back(f.pose);
  make_relative_to_first(estimate);
  // KITTI truth has no stamps: pair by seq, then evaluate() pairs the two equal lists by index.
  Trajectory gt, est;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].seq >= truth.size()) continue;
    gt.poses.push_back(truth.poses[frames[i].seq]);
    est.poses.push_back(estimate.poses[i]);
  }
  if (gt.size() < 2)
    throw api::conflict("session " + session + ": " + std::to_string(gt.size()) + " of its " +
                        std::to_string(frames.size()) + " scans with a pose have a ground truth pose (of " +
                        std::to_string(truth.size()) + "); at least 2 are needed");
  EvalOptions options;
  options.gt_name = "ground truth of session " + session;
  options.est_name = "session " + session;
  return evaluate(gt, est, options);
}

std::vector<std::size_t> evenly_spaced(std::size_t n, std::size_t at_most) {
  std::vector<std::size_t> out;
  if (n <= at_most || at_most < 2) {
    for (std::size_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  for (std::size_t k = 0; k < at_most; ++k) out.push_back((k * (n - 1) + (at_most - 1) / 2) / (at_most - 1));
  return out;
}

api::AccuracyReport accuracy_report(const Evaluation& ev, std::int64_t session_id, const std::string& state) {
  api::AccuracyReport r;
  r.session_id = session_id;
  r.state = state;
  r.frames_compared = ev.frames();
  r.evaluation = evaluation_json(ev);
  r.plots = eval_plot_names();
  for (const std::size_t i : evenly_spaced(ev.frames(), api::AccuracyReport::kReportMaxEntries)) {
    r.distance_m.push_back(ev.distance_m[i]);
    r.ate_m.push_back(ev.ate.errors[i]);
    r.estimate_xy.emplace_back(ev.est_aligned.poses[i].translation().head<2>());
    r.truth_xy.emplace_back(ev.gt.poses[i].translation().head<2>());
  }
  return r;
}

}  // namespace artslam::server
