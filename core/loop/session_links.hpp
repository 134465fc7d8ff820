#pragma once
#include <vector>

#include "core/config/slam_config.hpp"
#include "core/loop/relocalizer.hpp"
#include "core/types/prior_map.hpp"

namespace artslam {

// Loops between a session and sessions of its map that were mapped at the same time as it (issue 17): each was
// placed among the sessions done when it started, so neither is the other's prior and their back ends never
// compared them; both are in the map frame, to the centimetres their placements left. Every loop.min_interval
// metres along `session`, a keyframe with a keyframe of `others` within loop.search_radius is registered against
// the submap of `others` around it, from where the map frame puts it (Relocalizer::confirm): accepted under the
// fitness and overlap tests and within relocalization.max_disagreement of that pose. Returns the accepted ones
// (query: the index in `session`, map_keyframe: the index in `others`); none when loops or relocalisation are off.
std::vector<Placement> link_sessions(const std::vector<MapKeyframe>& session, const PriorMapConstPtr& others,
                                     const SlamConfig& config);

}  // namespace artslam
