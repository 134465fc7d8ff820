#include "core/eval/association.hpp"

#include <algorithm>
#include <cmath>

namespace artslam {

Association associate_by_index(std::size_t gt_count, std::size_t est_count) {
  Association pairs(std::min(gt_count, est_count));
  for (std::size_t i = 0; i < pairs.size(); ++i) pairs[i] = {i, i};
  return pairs;
}

Association associate_by_time(const std::vector<double>& gt_stamps, const std::vector<double>& est_stamps,
                              double max_dt) {
  struct Candidate {
    double dt;
    PosePair pair;
  };
  // Every gt stamp inside the window of each estimate is a candidate; windows are small, so this is
  // near-linear.
  std::vector<Candidate> candidates;
  for (std::size_t e = 0; e < est_stamps.size(); ++e) {
    const double t = est_stamps[e];
    auto it = std::lower_bound(gt_stamps.begin(), gt_stamps.end(), t - max_dt);
    for (; it != gt_stamps.end() && *it <= t + max_dt; ++it)
      candidates.push_back({std::abs(*it - t), {static_cast<std::size_t>(it - gt_stamps.begin()), e}});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.dt < b.dt; });

  std::vector<bool> gt_used(gt_stamps.size(), false), est_used(est_stamps.size(), false);
  Association pairs;
  for (const auto& c : candidates) {
    if (gt_used[c.pair.gt] || est_used[c.pair.est]) continue;
    gt_used[c.pair.gt] = est_used[c.pair.est] = true;
    pairs.push_back(c.pair);
  }
  std::sort(pairs.begin(), pairs.end(), [](const PosePair& a, const PosePair& b) { return a.est < b.est; });
  return pairs;
}

}  // namespace artslam
