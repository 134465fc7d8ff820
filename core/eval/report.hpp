#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "core/eval/evaluation.hpp"

namespace artslam {

// The evaluation as JSON, read by other tools; these keys stay:
// {"frames", "align", "ate": {"rmse","mean","median","std","max"},
//  "kitti": {"t_err_pct","r_err_deg_per_100m","lengths_m","segments"}, "rpe":
//  {"trans_rmse_m","rot_rmse_deg"}}
// and more besides. Values that do not exist (no KITTI segment fits) are null.
std::string evaluation_json(const Evaluation& evaluation);

// The table `artslam eval` prints.
std::string evaluation_table(const Evaluation& evaluation);

// The plots of an evaluation, by file name: trajectory.svg (top view of truth and aligned estimate,
// coloured by error) and error_over_distance.svg. A fixed list: callers match names against it.
const std::vector<std::string>& eval_plot_names();
// The SVG document of the plot `name` (one of eval_plot_names()); std::invalid_argument for another.
std::string eval_plot_svg(const Evaluation& evaluation, const std::string& name);

// Writes every plot of eval_plot_names() into dir (created if missing); returns their paths.
// Throws IoError naming the file that cannot be written.
std::vector<std::filesystem::path> write_eval_plots(const Evaluation& evaluation,
                                                    const std::filesystem::path& dir);

}  // namespace artslam
