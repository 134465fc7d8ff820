#include "core/eval/error_stats.hpp"

#include <algorithm>
#include <cmath>

namespace artslam {

ErrorStats error_stats(std::vector<double> errors) {
  ErrorStats s;
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0, sum_sq = 0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0;  // two passes: mean(e²) − mean² cancels badly when the errors are all alike
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(errors.begin(), errors.end());
  const std::size_t mid = errors.size() / 2;
  s.median = errors.size() % 2 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
  s.max = errors.back();
  return s;
}

}  // namespace artslam
