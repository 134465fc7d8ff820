#include "core/loop/session_links.hpp"

namespace artslam {

std::vector<Placement> link_sessions(const std::vector<MapKeyframe>& session, const PriorMapConstPtr& others,
                                     const SlamConfig& config) {
  std::vector<Placement> out;
  if (!config.loop.enabled || !config.loop.relocalization.enabled || !others || others->keyframes.empty() ||
      session.empty())
    return out;
  std::vector<ScanContext> contexts;  // the relocaliser's ring keys; confirm() itself does not use them
  contexts.reserve(others->keyframes.size());
  for (const MapKeyframe& m : others->keyframes)
    contexts.push_back(make_scan_context(*m.cloud, config.loop.scan_context, config.floor.sensor_height));
  const Relocalizer relocalizer(config.loop, config.registration, config.floor.sensor_height, others, std::move(contexts),
                                config.prefilter.downsample_resolution);
  const auto near_others = [&](const Eigen::Vector3d& p) {
    for (const MapKeyframe& m : others->keyframes)
      if ((m.pose.translation() - p).norm() <= config.loop.search_radius) return true;
    return false;
  };
  // A search every min_interval metres where the others are near, as the loop detector searches.
  double travelled = 0, last = -1e300;
  for (std::size_t i = 0; i < session.size(); ++i) {
    if (i > 0) travelled += (session[i].pose.translation() - session[i - 1].pose.translation()).norm();
    if (travelled - last < config.loop.min_interval || !session[i].cloud || session[i].cloud->empty() ||
        !near_others(session[i].pose.translation()))
      continue;
    last = travelled;
    Keyframe kf;
    kf.id = i;
    kf.stamp = session[i].stamp;
    kf.cloud = session[i].cloud;
    if (auto p = relocalizer.confirm(kf, session[i].pose)) out.push_back(*p);
  }
  return out;
}

}  // namespace artslam
