#include "core/loop/session_links.hpp"

namespace artslam {

namespace {

Relocalizer relocalizer_for(const PriorMapConstPtr& map, const SlamConfig& config) {
  std::vector<ScanContext> contexts;
  contexts.reserve(map->keyframes.size());
  for (const MapKeyframe& m : map->keyframes)
    contexts.push_back(make_scan_context(*m.cloud, config.loop.scan_context, config.floor.sensor_height));
  return Relocalizer(config.loop, config.registration, config.floor.sensor_height, map, std::move(contexts),
                     config.prefilter.downsample_resolution);
}

}  // namespace

std::vector<Placement> link_sessions(const std::vector<MapKeyframe>& session, const PriorMapConstPtr& others,
                                     const SlamConfig& config) {
  std::vector<Placement> out;
  if (!config.loop.enabled || !config.loop.relocalization.enabled || !others || others->keyframes.empty() ||
      session.empty())
    return out;
  const Relocalizer relocalizer = relocalizer_for(others, config);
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

std::optional<LatePlacement> place_session(const std::vector<MapKeyframe>& session, const PriorMapConstPtr& map,
                                           const SlamConfig& config) {
  if (!config.loop.enabled || !config.loop.relocalization.enabled || !map || map->keyframes.empty()) return std::nullopt;
  const Relocalizer relocalizer = relocalizer_for(map, config);
  PlacementSearch search(relocalizer, config.loop.min_interval);
  const auto pose = [&](std::uint64_t i) { return session[static_cast<std::size_t>(i)].pose; };
  double travelled = 0;
  for (std::size_t i = 0; i < session.size(); ++i) {
    if (i > 0) travelled += (session[i].pose.translation() - session[i - 1].pose.translation()).norm();
    if (!session[i].cloud || session[i].cloud->empty()) continue;
    Keyframe kf;
    kf.id = i;
    kf.stamp = session[i].stamp;
    kf.cloud = session[i].cloud;
    if (const auto placed = search.add(kf, travelled, pose, std::nullopt))
      return LatePlacement{placed->first, placed->second, relocalizer.searches()};
  }
  return std::nullopt;
}

}  // namespace artslam
