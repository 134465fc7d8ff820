#pragma once
#include <optional>
#include <string_view>
#include <vector>

#include "core/eval/error_stats.hpp"
#include "core/eval/umeyama.hpp"
#include "core/io/trajectory_io.hpp"

namespace artslam {

// How the estimate is brought onto the truth before the absolute error is taken.
enum class Alignment { none, se3, sim3 };
std::string_view to_string(Alignment alignment);
std::optional<Alignment> parse_alignment(std::string_view text);

// Absolute trajectory error: the distance between each true position and the aligned estimate's.
struct AteResult {
  Similarity3 transform;       // estimate -> truth frame
  std::vector<double> errors;  // metres, one per pose
  ErrorStats stats;
};

// gt and est are associated: pose i of one is pose i of the other (same size, ≥ 2 poses).
AteResult compute_ate(const Trajectory& gt, const Trajectory& est, Alignment alignment);

// Applies T to whole poses: position s·R·p + t, orientation R·R_i.
Trajectory transform_trajectory(const Trajectory& trajectory, const Similarity3& T);

}  // namespace artslam
