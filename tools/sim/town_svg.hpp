#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "tools/sim/town.hpp"

namespace artslam::sim {

// A top view of the town and the driven path, as SVG: buildings and cars as footprints, trees and
// poles as discs, streets in grey, the path coloured from start (blue) to end (red).
void write_town_svg(const std::filesystem::path& file, const Town& town, const std::vector<Eigen::Vector2d>& path);

}  // namespace artslam::sim
