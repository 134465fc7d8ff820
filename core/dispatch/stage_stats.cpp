#include "core/dispatch/stage_stats.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace artslam {

double StageStats::total_ms() const { return std::accumulate(durations_ms.begin(), durations_ms.end(), 0.0); }

double StageStats::mean_ms() const {
  return durations_ms.empty() ? 0.0 : total_ms() / static_cast<double>(durations_ms.size());
}

double StageStats::percentile_ms(double p) const {
  if (durations_ms.empty()) return 0.0;
  std::vector<double> sorted = durations_ms;
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  const auto rank = static_cast<std::size_t>(std::clamp(std::ceil(p / 100.0 * n), 1.0, n));
  return sorted[rank - 1];
}

}  // namespace artslam
