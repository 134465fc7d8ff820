#pragma once
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "core/types/keyframe.hpp"

namespace artslam {

// Loop closures scored against a known trajectory (the simulator's truth).
struct LoopCheckOptions {
  double revisit_radius = 10.0;      // m: keyframes this close (truth) ...
  double min_accum_distance = 25.0;  // m: ... and this far apart along the route are a revisit
  double max_error_m = 1.0;          // a loop whose relative pose is off the truth's by more is wrong
  double max_error_deg = 5.0;
  std::size_t near = 2;  // keyframes: a loop whose newer end is this close to a revisit place closes it
};

struct LoopCheck {
  std::size_t correct = 0, wrong = 0;  // accepted loops
  // Revisit places: maximal runs of consecutive keyframes that each have an older revisit partner.
  std::size_t revisits = 0, revisits_closed = 0;
  std::vector<std::pair<std::size_t, std::size_t>> missed;  // keyframe index ranges of places with no loop
};

// `truth`: the true pose of keyframe i (loops name keyframes by index, LoopClosure::from/to). Distances
// along the route are the truth's own.
LoopCheck check_loops(const std::vector<Eigen::Isometry3d>& truth, const std::vector<LoopClosure>& loops,
                      const LoopCheckOptions& options = {});

}  // namespace artslam
