#pragma once
#include <limits>

namespace artslam {

// The valid range of a numeric config field, in the field's own unit. Checked when a file is
// loaded (so the error can point at the line) and again by validate() for configs built in code.
struct Limits {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  // true: the bound itself is invalid (strictly greater than min)
  bool max_open = false;  // true: strictly less than max

  constexpr bool contains(double x) const {
    return (min_open ? x > min : x >= min) && (max_open ? x < max : x <= max);
  }
};

constexpr Limits any_value() { return {}; }
constexpr Limits positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
constexpr Limits at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
constexpr Limits between(double lo, double hi) { return {lo, hi, false, false}; }
// (lo, hi]: e.g. a tolerance that must be positive but may not exceed a measured ceiling.
constexpr Limits above_up_to(double lo, double hi) { return {lo, hi, true, false}; }

}  // namespace artslam
