#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace artslam {

// Hand-written SVG plots (no plotting library on the target systems). Both return a whole document.

// Top view (x-y, equal scale on both axes) of the truth and the aligned estimate; the estimate is
// coloured by its per-pose error (viridis, with a colour bar), with a scale bar in metres.
// est_xy and errors_m have one entry per pose; gt_xy may differ in length.
std::string trajectory_svg(const std::vector<Eigen::Vector2d>& gt_xy,
                           const std::vector<Eigen::Vector2d>& est_xy, const std::vector<double>& errors_m,
                           const std::string& title);

// Per-pose error against distance travelled along the truth, with the RMSE as a dashed line.
std::string error_over_distance_svg(const std::vector<double>& distance_m,
                                    const std::vector<double>& errors_m, const std::string& title);

}  // namespace artslam
