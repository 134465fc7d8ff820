#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "core/geo/enu_frame.hpp"
#include "core/types/sensors.hpp"

namespace artslam {

struct GpsScreenStats {
  std::size_t accepted = 0, nonfinite = 0, zero = 0, bad_status = 0, jumps = 0;
  std::size_t rejected() const { return nonfinite + zero + bad_status + jumps; }
};

// Which fixes may become position priors (issue 5: bad GPS never bends the map): finite coordinates
// inside WGS84 ranges, not the (0, 0) a receiver writes without a solution, a status of at least a single
// fix, and no jump: farther than max_jump_m plus max_speed_mps·dt from the last accepted fix. A run of three
// mutually consistent "jumps" is taken as the receiver having been right and the earlier fixes wrong: the
// track re-anchors there; if fewer good fixes stood behind the old anchor, they are withdrawn as outliers. Each rejection is counted
// and, when `warnings` is given, explained.
std::vector<GpsFix> screen_gps(const std::vector<GpsFix>& fixes, double max_jump_m, GpsScreenStats* stats = nullptr,
                               std::vector<std::string>* warnings = nullptr, double max_speed_mps = 70.0);

}  // namespace artslam
