#pragma once
#include "core/config/slam_config.hpp"

namespace artslam {

// Iteratively reweighted least squares weight of a residual of Euclidean length `r` (m):
// Huber keeps full weight up to `width` then falls as width/r; Cauchy falls as 1/(1 + (r/width)²).
// Applied to the pair distance, not the Mahalanobis norm, so that the width stays in metres.
inline double robust_weight(RobustKernel kernel, double width, double r) {
  switch (kernel) {
    case RobustKernel::kHuber: return r <= width ? 1.0 : width / r;
    case RobustKernel::kCauchy: return 1.0 / (1.0 + (r * r) / (width * width));
    case RobustKernel::kNone: break;
  }
  return 1.0;
}

}  // namespace artslam
