#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "core/eval/report.hpp"
#include "core/io/io_error.hpp"
#include "core/io/kitti_calib.hpp"
#include "core/io/trajectory_format.hpp"
#include "tools/cli/commands.hpp"

namespace artslam::cli {

namespace {

struct EvalCliOptions {
  std::string gt, est, gt_format = "auto", est_format = "auto", calib, align = "se3", json, plot_dir;
  double max_dt = 0.02;
};

std::optional<TrajectoryFormat> format_of(const std::string& text) {
  return text == "auto" ? std::nullopt : parse_trajectory_format(text);
}

void run(const EvalCliOptions& o) {
  Trajectory gt = read_trajectory(o.gt, format_of(o.gt_format));
  const Trajectory est = read_trajectory(o.est, format_of(o.est_format));
  // KITTI truth is the left camera's path; the estimate is the LiDAR's.
  if (!o.calib.empty()) gt = camera_to_lidar(gt, read_kitti_odometry_tr(o.calib));

  EvalOptions options;
  options.align = *parse_alignment(o.align);
  options.max_dt = o.max_dt;
  options.gt_name = o.gt;
  options.est_name = o.est;
  const Evaluation ev = evaluate(gt, est, options);
  std::cout << evaluation_table(ev);

  if (!o.json.empty()) {
    const auto parent = std::filesystem::path(o.json).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    std::ofstream out(o.json, std::ios::trunc);
    if (!out) throw IoError(o.json, "cannot create file");
    out << evaluation_json(ev) << '\n';
    if (!out) throw IoError(o.json, "write failed");
    std::cout << "  json            " << o.json << '\n';
  }
  std::filesystem::path plot_dir = o.plot_dir;
  if (plot_dir.empty() && !o.json.empty()) plot_dir = std::filesystem::path(o.json).parent_path();
  if (plot_dir.empty() && !o.json.empty()) plot_dir = ".";
  if (!plot_dir.empty())
    for (const auto& file : write_eval_plots(ev, plot_dir))
      std::cout << "  plot            " << file.string() << '\n';
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalCliOptions>();
  auto* cmd =
      app.add_subcommand("eval", "Compare an estimated trajectory with the truth: ATE, KITTI error, RPE");
  cmd->add_option("--gt", o->gt, "Ground-truth trajectory (KITTI poses or TUM)")->required();
  cmd->add_option("--est", o->est, "Estimated trajectory (LiDAR poses; KITTI or TUM)")->required();
  const auto formats = CLI::IsMember({"auto", "kitti", "tum"});
  cmd->add_option("--gt-format", o->gt_format, "kitti, tum, or auto (from the numbers per line)")
      ->check(formats)
      ->capture_default_str();
  cmd->add_option("--est-format", o->est_format, "kitti, tum, or auto")
      ->check(formats)
      ->capture_default_str();
  cmd->add_option("--calib", o->calib,
                  "KITTI odometry calib.txt; its Tr turns the camera truth into LiDAR poses (Tr^-1 P Tr)");
  cmd->add_option("--align", o->align, "Alignment before ATE: se3, sim3 (with scale) or none")
      ->check(CLI::IsMember({"se3", "sim3", "none"}))
      ->capture_default_str();
  cmd->add_option("--max-dt", o->max_dt, "Largest stamp difference [s] of a pair (TUM on both sides)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--json", o->json, "Write the results as JSON to this file");
  cmd->add_option("--plot-dir", o->plot_dir,
                  "Write trajectory.svg and error_over_distance.svg here (default: next to --json)");
  cmd->callback([o] { run(*o); });
}

}  // namespace artslam::cli
