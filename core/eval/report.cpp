#include "core/eval/report.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "artslam/version.hpp"
#include "core/eval/plot_svg.hpp"
#include "core/io/io_error.hpp"

namespace artslam {

namespace {

// JSON has no NaN; nlohmann would write null anyway, but say so on purpose.
nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

std::string segments(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " segment" : " segments");
}

std::string length_range(const std::vector<double>& lengths) {
  if (lengths.empty()) return "none";
  return fixed(lengths.front(), 0) + (lengths.size() > 1 ? ".." + fixed(lengths.back(), 0) : "") + " m";
}

void write_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  if (!out) throw IoError(file, "cannot create file");
  out << text;
  if (!out) throw IoError(file, "write failed");
}

}  // namespace

std::string evaluation_json(const Evaluation& ev) {
  using nlohmann::json;
  const auto& a = ev.ate.stats;
  const auto& k = ev.kitti;
  json per_length = json::array();
  for (const auto& l : k.per_length)
    per_length.push_back({{"length_m", l.length_m},
                          {"segments", l.segments},
                          {"t_err_pct", l.t_err_pct},
                          {"r_err_deg_per_100m", l.r_err_deg_per_100m}});
  const auto& T = ev.ate.transform;
  json rotation = json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({T.rotation(r, 0), T.rotation(r, 1), T.rotation(r, 2)});

  json j = {
      {"gt", ev.gt_name},
      {"est", ev.est_name},
      {"frames", ev.frames()},
      {"gt_poses", ev.gt_poses},
      {"est_poses", ev.est_poses},
      {"association", ev.by_time ? "timestamp" : "index"},
      {"align", std::string(to_string(ev.align))},
      {"alignment",
       {{"scale", T.scale},
        {"rotation", rotation},
        {"translation", {T.translation.x(), T.translation.y(), T.translation.z()}}}},
      {"path_length_m", ev.path_length_m()},
      {"ate", {{"rmse", a.rmse}, {"mean", a.mean}, {"median", a.median}, {"std", a.std}, {"max", a.max}}},
      {"kitti",
       {{"t_err_pct", number_or_null(k.t_err_pct)},
        {"r_err_deg_per_100m", number_or_null(k.r_err_deg_per_100m)},
        {"r_err_deg_per_m", number_or_null(k.r_err_deg_per_100m / 100)},  // the devkit's unit
        {"lengths_m", k.lengths_m},
        {"segments", k.segments.size()},
        {"short_segments", k.short_segments},
        {"per_length", per_length}}},
      {"kitti_short",
       {{"t_err_pct", number_or_null(ev.kitti_short.t_err_pct)},
        {"r_err_deg_per_100m", number_or_null(ev.kitti_short.r_err_deg_per_100m)},
        {"segments", ev.kitti_short.segments.size()}}},
      {"rpe",
       {{"pairs", ev.rpe.trans_m.size()},
        {"trans_rmse_m", ev.rpe.trans_rmse_m},
        {"trans_mean_m", ev.rpe.trans_mean_m},
        {"rot_rmse_deg", ev.rpe.rot_rmse_deg},
        {"rot_mean_deg", ev.rpe.rot_mean_deg}}},
      {"warnings", ev.warnings},
      {"version", std::string(kVersion) + " (" + kGitRevision + ")"}};
  if (ev.by_time) j["max_dt_s"] = ev.max_dt;
  return j.dump(2);
}

std::string evaluation_table(const Evaluation& ev) {
  std::ostringstream out;
  auto row = [&out](const std::string& key, const std::string& value) {
    out << "  " << std::left << std::setw(16) << key << value << '\n';
  };
  out << ev.est_name << " vs " << ev.gt_name << '\n';
  row("frames", std::to_string(ev.frames()) + " associated by " + (ev.by_time ? "timestamp" : "index") +
                    " (truth " + std::to_string(ev.gt_poses) + ", estimate " + std::to_string(ev.est_poses) +
                    ")");
  row("path length", fixed(ev.path_length_m(), 2) + " m along the truth");

  const auto& a = ev.ate.stats;
  std::string align = std::string(to_string(ev.align));
  if (ev.align == Alignment::sim3) align += ", scale " + fixed(ev.ate.transform.scale, 5);
  row("ATE [m]", "rmse " + fixed(a.rmse, 4) + "  mean " + fixed(a.mean, 4) + "  median " +
                     fixed(a.median, 4) + "  std " + fixed(a.std, 4) + "  max " + fixed(a.max, 4) +
                     "  (align " + align + ")");

  const auto& k = ev.kitti;
  if (k.segments.empty()) {
    row("KITTI", "n/a: path too short for a 10 m segment");
  } else {
    row("KITTI", "t_err " + fixed(k.t_err_pct, 4) + " %  r_err " + fixed(k.r_err_deg_per_100m, 4) +
                     " deg/100m  (" + segments(k.segments.size()) + " of " + length_range(k.lengths_m) +
                     ", no alignment)");
    if (k.short_segments)
      row("", "no 100 m segment fits: SHORT segments 10..80 m instead of the benchmark's 100..800 m");
    for (const auto& l : k.per_length)
      row("  " + fixed(l.length_m, 0) + " m", "t_err " + fixed(l.t_err_pct, 4) + " %  r_err " +
                                                  fixed(l.r_err_deg_per_100m, 4) + " deg/100m  (" +
                                                  segments(l.segments) + ")");
  }
  row("RPE (frame)", "trans rmse " + fixed(ev.rpe.trans_rmse_m, 4) + " m  mean " +
                         fixed(ev.rpe.trans_mean_m, 4) + " m  |  rot rmse " + fixed(ev.rpe.rot_rmse_deg, 4) +
                         " deg  mean " + fixed(ev.rpe.rot_mean_deg, 4) + " deg");
  for (const auto& w : ev.warnings) out << "  warning: " << w << '\n';
  return out.str();
}

const std::vector<std::string>& eval_plot_names() {
  static const std::vector<std::string> names = {"trajectory.svg", "error_over_distance.svg"};
  return names;
}

std::string eval_plot_svg(const Evaluation& ev, const std::string& plot) {
  // File names only: full paths do not fit a title.
  const std::string name = std::filesystem::path(ev.est_name).filename().string() + " vs " +
                           std::filesystem::path(ev.gt_name).filename().string();
  if (plot == "trajectory.svg") {
    std::vector<Eigen::Vector2d> gt_xy, est_xy;
    for (const auto& p : ev.gt.poses) gt_xy.emplace_back(p.translation().head<2>());
    for (const auto& p : ev.est_aligned.poses) est_xy.emplace_back(p.translation().head<2>());
    return trajectory_svg(gt_xy, est_xy, ev.ate.errors,
                          name + ": top view, align " + std::string(to_string(ev.align)) + ", ATE rmse " +
                              fixed(ev.ate.stats.rmse, 3) + " m");
  }
  if (plot == "error_over_distance.svg")
    return error_over_distance_svg(ev.distance_m, ev.ate.errors, name + ": ATE over distance");
  throw std::invalid_argument("no evaluation plot named '" + plot + "'");
}

std::vector<std::filesystem::path> write_eval_plots(const Evaluation& ev, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir, "cannot create folder: " + ec.message());
  std::vector<std::filesystem::path> files;
  for (const auto& plot : eval_plot_names()) {
    files.push_back(dir / plot);
    write_file(files.back(), eval_plot_svg(ev, plot));
  }
  return files;
}

}  // namespace artslam
