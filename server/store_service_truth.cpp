#include <algorithm>

#include "api/bodies.hpp"
#include "api/errors.hpp"
#include "core/eval/report.hpp"
#include "server/accuracy_report.hpp"
#include "server/store_errors.hpp"
#include "server/store_service.hpp"

// Loop closures, ground truth and the accuracy report (docs/api.md).

namespace artslam::server {

std::vector<api::LoopView> StoreService::loops(const std::string& map, const std::optional<std::string>& session) {
  const auto m = resolve_map(map);
  std::optional<storage::SessionId> one;
  if (session) one = resolve_session(m, *session).id;
  return answer_errors([&] {
    std::vector<api::LoopView> out;
    for (const auto& l : store_.loop_edges(m.id, one))
      out.push_back({l.session_id, std::nullopt, l.from, l.to, l.from_scan, l.to_scan, l.from_position, l.to_position,
                     l.fitness});
    // Loops across sessions: a session's keyframe to an earlier session's (listed with the later session).
    for (const auto& l : store_.cross_session_loops(m.id, one))
      out.push_back({l.session, l.map_session, l.map_keyframe_id, l.keyframe_id, l.map_scan, l.scan, l.map_position,
                     l.position, l.fitness});
    return out;
  });
}

std::size_t StoreService::put_ground_truth(const std::string& map, const std::string& session, const Trajectory& truth) {
  refuse_if_stopping();
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  answer_errors([&] { store_.put_ground_truth(s.id, truth); });
  log_.info("session " + std::to_string(s.id) + " '" + s.name + "': ground truth of " + std::to_string(truth.size()) +
            " poses stored");
  return truth.size();
}

Evaluation StoreService::evaluate_against_truth(const storage::SessionInfo& s) const {
  const std::string name = "'" + s.name + "'";
  const Trajectory truth = answer_errors([&] { return store_.get_ground_truth(s.id); });
  if (truth.poses.empty()) throw api::not_found("session " + name + " has no ground truth");
  const auto frames = answer_errors([&] { return store_.optimized_frame_poses(s.id); });
  if (frames.empty()) throw api::conflict("session " + name + " has no scan poses yet: nothing to compare");
  return evaluate_session(truth, frames, name);
}

api::AccuracyReport StoreService::report(const std::string& map, const std::string& session) {
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  return accuracy_report(evaluate_against_truth(s), s.id, std::string(storage::to_string(s.state)));
}

api::Download StoreService::report_plot(const std::string& map, const std::string& session, const std::string& plot) {
  const auto m = resolve_map(map);
  const auto s = resolve_session(m, session);
  const auto& names = eval_plot_names();
  if (std::find(names.begin(), names.end(), plot) == names.end()) throw api::not_found("no report plot named '" + plot + "'");
  api::Download d;
  d.content_type = api::kSvgType;
  d.body = eval_plot_svg(evaluate_against_truth(s), plot);
  return d;
}

}  // namespace artslam::server
