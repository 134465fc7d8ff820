#pragma once
#include <optional>
#include <vector>

#include "core/types/sensors.hpp"

namespace artslam {

// The GPS position at `stamp`, linearly interpolated between the two fixes around it (sorted by stamp), when
// both are closer in time than max_gap_s; a fix within 1 ms of the stamp is taken as it is. The result keeps
// the worse status and covariance of the two. Nothing when the stamp lies outside the fixes or in a gap.
std::optional<GpsFix> interpolate_gps(const std::vector<GpsFix>& fixes, double stamp, double max_gap_s);

}  // namespace artslam
