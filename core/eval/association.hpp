#pragma once
#include <cstddef>
#include <vector>

namespace artslam {

// One estimated pose and the true pose of the same instant.
struct PosePair {
  std::size_t gt = 0;
  std::size_t est = 0;
  bool operator==(const PosePair&) const = default;
};
using Association = std::vector<PosePair>;

// KITTI files carry no stamps: frame i of one is frame i of the other (the first min(n, m) frames).
Association associate_by_index(std::size_t gt_count, std::size_t est_count);

// TUM files: pairs whose stamps differ by at most max_dt seconds, each pose used at most once, the
// closest pairs first (as TUM's associate.py). Both stamp lists ascend. Returned in estimate order.
Association associate_by_time(const std::vector<double>& gt_stamps, const std::vector<double>& est_stamps,
                              double max_dt);

}  // namespace artslam
