#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "tools/sim/sim_config.hpp"
#include "tools/sim/world.hpp"

namespace artslam::sim {

// A generated town and the route the vehicle drives through it (a polyline on the ground, in ENU
// metres, starting at the origin).
struct Town {
  std::shared_ptr<const World> world;
  std::vector<Eigen::Vector2d> route;  // corners of the driven path (right lane), before rounding
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> streets;  // centre lines, for pictures
  double street_width = 12.0;
};

// Seeded and deterministic: the same config gives the same town, bit for bit.
Town generate_town(const SimConfig& config);

}  // namespace artslam::sim
