#pragma once
#include <vector>

namespace artslam {

// Summary of a list of non-negative errors. All zero for an empty list.
struct ErrorStats {
  double rmse = 0;
  double mean = 0;
  double median = 0;  // mean of the two middle values for an even count
  double std = 0;     // population standard deviation (divides by N, as numpy and evo)
  double max = 0;
};

ErrorStats error_stats(std::vector<double> errors);

}  // namespace artslam
