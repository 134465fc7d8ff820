#include "core/eval/loop_check.hpp"

#include <cmath>
#include <stdexcept>

#include "core/util/geometry.hpp"

namespace artslam {

LoopCheck check_loops(const std::vector<Eigen::Isometry3d>& truth, const std::vector<LoopClosure>& loops,
                      const LoopCheckOptions& options) {
  LoopCheck check;
  const std::size_t n = truth.size();
  std::vector<double> along(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    along[i] = along[i - 1] + (truth[i].translation() - truth[i - 1].translation()).norm();

  std::vector<char> ok(loops.size(), 0);
  for (std::size_t l = 0; l < loops.size(); ++l) {
    const auto& loop = loops[l];
    if (loop.from >= n || loop.to >= n) throw std::invalid_argument("loop check: a loop names a keyframe past the truth");
    const Eigen::Isometry3d error = (truth[loop.from].inverse() * truth[loop.to]).inverse() * loop.relative;
    ok[l] = error.translation().norm() <= options.max_error_m &&
            rotation_angle(error.linear()) <= options.max_error_deg * M_PI / 180.0;
    ++(ok[l] ? check.correct : check.wrong);
  }

  // Revisit places, O(n²): fine for the thousands of keyframes of a test drive.
  std::vector<char> revisiting(n, 0);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < j && !revisiting[j]; ++i)
      revisiting[j] = along[j] - along[i] >= options.min_accum_distance &&
                      (truth[j].translation() - truth[i].translation()).norm() <= options.revisit_radius;
  for (std::size_t j = 0; j < n;) {
    if (!revisiting[j]) {
      ++j;
      continue;
    }
    std::size_t last = j;
    while (last + 1 < n && revisiting[last + 1]) ++last;
    ++check.revisits;
    bool closed = false;
    for (std::size_t l = 0; l < loops.size() && !closed; ++l)
      closed = ok[l] && loops[l].to + options.near >= j && loops[l].to <= last + options.near;
    if (closed) ++check.revisits_closed;
    else check.missed.emplace_back(j, last);
    j = last + 1;
  }
  return check;
}

}  // namespace artslam
