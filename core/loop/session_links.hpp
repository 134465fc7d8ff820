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

// A session that had nothing to be placed in while it ran (it and the map's first sessions were mapped at the same
// time) placed after the fact: its keyframes, in order, through the back end's placement search (PlacementSearch),
// their poses in the session's own frame. The proposal and its confirmation (query: the index in `session`), and
// the searches it took; then proposal.pose · session[query].pose⁻¹ takes the session into the map frame.
struct LatePlacement {
  Placement proposed, confirmed;
  std::size_t searches = 0;
};
std::optional<LatePlacement> place_session(const std::vector<MapKeyframe>& session, const PriorMapConstPtr& map,
                                           const SlamConfig& config);

}  // namespace artslam
