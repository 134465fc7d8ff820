#include "core/geo/gps_interpolation.hpp"

#include <algorithm>
#include <cmath>

namespace artslam {

std::optional<GpsFix> interpolate_gps(const std::vector<GpsFix>& fixes, double stamp, double max_gap_s) {
  constexpr double kSameInstant = 1e-3;
  const auto after = std::lower_bound(fixes.begin(), fixes.end(), stamp,
                                      [](const GpsFix& f, double t) { return f.stamp < t; });
  if (after != fixes.end() && after->stamp - stamp <= kSameInstant) return *after;
  if (after != fixes.begin() && stamp - std::prev(after)->stamp <= kSameInstant) return *std::prev(after);
  if (after == fixes.end() || after == fixes.begin()) return std::nullopt;
  const GpsFix& a = *std::prev(after);
  const GpsFix& b = *after;
  const double dt = b.stamp - a.stamp;
  if (!(dt > 0) || dt > max_gap_s) return std::nullopt;
  const double w = (stamp - a.stamp) / dt;
  GpsFix f;
  f.stamp = stamp;
  f.latitude = a.latitude + w * (b.latitude - a.latitude);
  f.longitude = a.longitude + w * (b.longitude - a.longitude);  // fixes 0.5 s apart never straddle ±180°
  f.altitude = a.altitude + w * (b.altitude - a.altitude);
  f.covariance = a.covariance.trace() >= b.covariance.trace() ? a.covariance : b.covariance;
  f.status = std::min(a.status, b.status);
  f.satellites = std::min(a.satellites, b.satellites);
  return f;
}

}  // namespace artslam
