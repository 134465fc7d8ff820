#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "artslam/version.hpp"
#include "core/config/config.hpp"
#include "core/eval/evaluation.hpp"
#include "core/eval/georef_eval.hpp"
#include "core/eval/loop_check.hpp"
#include "core/eval/report.hpp"
#include "core/io/dataset.hpp"
#include "core/io/io_error.hpp"
#include "core/io/kitti_calib.hpp"
#include "core/io/trajectory_format.hpp"
#include "core/map/map_products.hpp"
#include "core/pipeline/offline_run.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/dataset_options.hpp"
#include "tools/cli/graph_report.hpp"
#include "tools/cli/progress_bar.hpp"
#include "tools/cli/store_run.hpp"

namespace artslam::cli {

namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string dataset, output, gt, gt_format = "auto", calib;
  std::vector<std::string> configs;
  bool sequential = false, no_eval = false;
  DriveOptions drive;
  StoreRunOptions store;
};

nlohmann::json module_stats(const std::vector<StageStats>& stages) {
  nlohmann::json modules = nlohmann::json::object();
  for (const auto& s : stages)
    modules[s.name] = {{"ms_mean", s.mean_ms()},        {"ms_p95", s.percentile_ms(95)},
                       {"ms_max", s.percentile_ms(100)}, {"calls", s.processed},
                       {"failed", s.failed},             {"max_queue_depth", s.max_queue_depth}};
  return modules;
}

MapProductsReport write_outputs(const fs::path& out, const OfflineRun& run, const SlamConfig& config) {
  fs::create_directories(out);
  const Trajectory frames = run.trajectory();
  write_kitti_trajectory(out / "poses_kitti.txt", frames);
  write_tum_trajectory(out / "poses_tum.txt", frames);
  write_kitti_trajectory(out / "keyframes_kitti.txt", run.keyframe_trajectory());
  write_kitti_trajectory(out / "poses_map_kitti.txt", run.map_trajectory());  // ENU when GPS placed the map
  Trajectory odometry;
  for (const auto& f : run.odometry) odometry.poses.push_back(f.pose);
  write_kitti_trajectory(out / "odometry_kitti.txt", odometry);  // front end only, before the back end
  // The map products (docs/map-products.md): map.pcd, map.ply, map.bt in the map frame and, when GPS placed
  // the map (run.enu), the ENU/UTM/ECEF clouds, trajectory.geojson and georef.json. Every keyframe cloud at
  // its optimised pose, merged on the fly (memory follows the occupied voxels).
  std::vector<Eigen::Isometry3d> scan_poses;  // map frame (OfflineRun::frames)
  for (const auto& f : run.frames) scan_poses.push_back(f.pose);
  const MapProductsReport products = write_map_products(
      out, map_products_input(run.keyframes, run.keyframe_poses, std::move(scan_poses), run.enu), config.map);
  std::ofstream loops(out / "loops.txt");
  loops << "# from_keyframe to_keyframe fitness_m2 yaw_guess_rad tx ty tz  (pose of `to` in the frame of `from`)\n";
  for (const auto& l : run.loops)
    loops << l.from << ' ' << l.to << ' ' << l.fitness << ' ' << l.yaw_guess << ' ' << l.relative.translation().x()
          << ' ' << l.relative.translation().y() << ' ' << l.relative.translation().z() << '\n';
  // loops.json: each accepted loop with both scans, the registration and the Scan Context evidence.
  nlohmann::json loops_json = nlohmann::json::array();
  for (const auto& l : run.loops) {
    nlohmann::json T = nlohmann::json::array();
    for (int r = 0; r < 4; ++r) T.push_back({l.relative.matrix()(r, 0), l.relative.matrix()(r, 1),
                                             l.relative.matrix()(r, 2), l.relative.matrix()(r, 3)});
    loops_json.push_back({{"from_keyframe", l.from},
                          {"to_keyframe", l.to},
                          {"from_scan", run.keyframes.at(l.from)->scan_seq},
                          {"to_scan", run.keyframes.at(l.to)->scan_seq},
                          {"fitness_m2", l.fitness},
                          {"overlap", l.overlap},
                          {"scan_context_distance", l.scan_context_distance},
                          {"scan_context_yaw_rad", l.yaw_guess},
                          {"T_from_to", T}});
  }
  std::ofstream(out / "loops.json") << loops_json.dump(2) << '\n';
  std::ofstream index(out / "keyframes_index.txt");
  for (const auto& kf : run.keyframes) index << kf->scan_seq << '\n';
  std::ofstream floors(out / "floor_coeffs.txt");
  floors << "# scan_seq stamp a b c d  (a x + b y + c z + d = 0 in the scan's sensor frame)\n" << std::setprecision(9);
  for (const auto& f : run.floors)
    floors << f.scan_seq << ' ' << std::fixed << std::setprecision(6) << f.stamp << std::defaultfloat
           << std::setprecision(9) << ' ' << f.coeffs[0] << ' ' << f.coeffs[1] << ' ' << f.coeffs[2] << ' '
           << f.coeffs[3] << '\n';
  if (!index || !floors) throw IoError(out, "cannot write the run's outputs");
  return products;
}

nlohmann::json gps_report(const OfflineRun& run, const Dataset& dataset) {
  const auto& s = run.gps_screen;
  const auto& u = run.gps_usage;
  nlohmann::json j = {{"fixes", dataset.gps.size()},
                      {"accepted", s.accepted},
                      {"rejected", {{"nonfinite", s.nonfinite}, {"zero", s.zero}, {"bad_status", s.bad_status},
                                    {"jumps", s.jumps}, {"gated", u.gated}}},
                      {"warnings", run.gps_warnings.size()},
                      {"keyframe_priors", u.priors},
                      {"keyframes_without_fix", u.no_fix},
                      {"imu_orientation_priors", u.imu_priors},
                      {"aligned_to_enu", u.aligned}};
  if (u.aligned_at) j["aligned_at_keyframe"] = *u.aligned_at;
  j["noise_scale_enu"] = {u.noise_scale.x(), u.noise_scale.y(), u.noise_scale.z()};
  j["bias_noise_scale_enu"] = {u.bias_noise_scale.x(), u.bias_noise_scale.y(), u.bias_noise_scale.z()};
  if (u.imu_misalignment) {
    const Eigen::Vector3d deg = *u.imu_misalignment * 180.0 / M_PI;
    j["imu_misalignment_deg"] = {deg.x(), deg.y(), deg.z()};
  }
  if (run.enu) {
    const GeoPoint& o = run.enu->origin();
    j["map_origin"] = {{"latitude", o.latitude}, {"longitude", o.longitude}, {"height", o.altitude},
                       {"datum", "WGS84 ellipsoid"}};
  }
  return j;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "Run ART-SLAM offline on a dataset and write trajectories and a report");
  cmd->add_option("dataset", o->dataset, "Drive folder or bag (see artslam info)")->required();
  add_drive_options(*cmd, o->drive);
  cmd->add_option("-c,--config", o->configs, "YAML config overlays on the defaults, applied in order");
  cmd->add_option("-o,--output", o->output, "Output folder")->required();
  cmd->add_flag("--sequential", o->sequential, "One thread, deterministic (bit-identical runs)");
  cmd->add_option("--gt", o->gt, "Ground truth trajectory to evaluate against (default: the dataset's own)");
  cmd->add_option("--gt-format", o->gt_format, "kitti | tum | auto")->capture_default_str();
  cmd->add_option("--calib", o->calib, "KITTI odometry calib.txt: the truth is camera poses, convert with Tr");
  cmd->add_flag("--no-eval", o->no_eval, "Do not evaluate even when ground truth is available");
  cmd->add_option("--store", o->store.store, "Write into (and resume from) this map store: a SQLite file (or sqlite:FILE)");
  cmd->add_option("--map", o->store.map, "Map in the store")->capture_default_str();
  cmd->add_option("--session", o->store.session, "Session in the map (default: the dataset folder's name)");
  cmd->add_flag("--localize", o->store.localize,
                "With --store: place the drive in the map's earlier sessions and track it there, changing nothing of the map");
  cmd->callback([o] {
    SlamConfig config = load_config_layers(o->configs);
    if (o->sequential) config.run.threaded = false;
    const Dataset dataset = open_drive(o->dataset, o->drive);
    for (const auto& w : dataset.warnings) std::cerr << "warning: " << w << '\n';
    const fs::path out = o->output;
    if (!o->store.store.empty()) {
      run_into_store(dataset, config, o->store, out);
      return;
    }

    ProgressBar bar("run", dataset.size());
    const OfflineRun run = run_offline(dataset, config, [&](std::size_t d, std::size_t) { bar.update(d); });
    bar.finish();
    const MapProductsReport products = write_outputs(out, run, config);
    for (const auto& note : products.notes) std::cerr << "warning: " << note << '\n';

    // What the keyframes keep: their filtered clouds (points and intensities).
    std::size_t keyframe_bytes = 0;
    for (const auto& kf : run.keyframes)
      keyframe_bytes += kf->cloud->points.size() * sizeof(Eigen::Vector3f) + kf->cloud->intensity.size() * sizeof(float);
    const double keyframe_mb = static_cast<double>(keyframe_bytes) / (1024.0 * 1024.0);
    nlohmann::json unreadable = nlohmann::json::array();
    for (const auto& [seq, error] : run.unreadable) {
      unreadable.push_back({{"seq", seq}, {"error", error}});
      std::cerr << "warning: scan " << seq << " unreadable, processed as empty: " << error << '\n';
    }
    std::size_t degraded = 0, matched = 0;
    nlohmann::json degraded_list = nlohmann::json::array();
    for (const auto& f : run.frames) {
      matched += f.matched;
      if (f.degraded) ++degraded, degraded_list.push_back({{"seq", f.seq}, {"reason", f.degraded_reason}});
    }
    nlohmann::json report = {
        {"dataset", {{"path", dataset.root.string()}, {"kind", std::string(to_string(dataset.kind))}}},
        {"frames", run.frames.size()},
        {"keyframes", run.keyframes.size()},
        {"matched_frames", matched},
        {"floors", run.floors.size()},
        {"loops", run.loops.size()},
        {"gps_fixes_used", run.gps_usage.priors},
        {"gps", gps_report(run, dataset)},
        {"wall_s", run.processing_s},
        {"scans_per_s", run.processing_s > 0 ? static_cast<double>(run.frames.size()) / run.processing_s : 0.0},
        {"cpu_s", run.processing_cpu_s},
        {"cpu_ms_per_scan", run.frames.empty() ? 0.0 : 1000.0 * run.processing_cpu_s / static_cast<double>(run.frames.size())},
        {"peak_rss_mb", run.peak_rss_mb},
        {"keyframe_clouds_mb", keyframe_mb},
        {"mb_per_1000_keyframes",
         run.keyframes.empty() ? 0.0 : keyframe_mb * 1000.0 / static_cast<double>(run.keyframes.size())},
        {"degraded_frames", degraded},
        {"degraded", degraded_list},
        {"dropped_nonfinite_points", run.dropped_nonfinite},
        {"unreadable_scans", unreadable},
        {"mode", config.run.threaded ? "threaded" : "sequential"},
        {"modules", module_stats(run.stages)},
        {"frontend_stall_ms", run.frontend_stall_ms},
        {"graph", graph_report(run.chi2)},
        {"map_products", nlohmann::json::parse(map_products_json(products))},
        {"config", nlohmann::json::parse(to_json(config))},
        {"version", std::string(kVersion) + " (" + kGitRevision + ")"}};

    // Ground truth: the one named, else the dataset's own.
    std::optional<Trajectory> truth;
    if (!o->gt.empty()) {
      truth = read_trajectory(o->gt, parse_trajectory_format(o->gt_format));
      if (!o->calib.empty()) truth = camera_to_lidar(*truth, read_kitti_odometry_tr(o->calib));
    } else if (dataset.ground_truth && !o->no_eval) {
      truth = dataset.load_ground_truth();
    }
    if (truth && !o->no_eval) {
      EvalOptions options;
      options.gt_name = o->gt.empty() ? "dataset ground truth" : o->gt;
      options.est_name = (out / "poses_kitti.txt").string();
      Trajectory est = run.trajectory();
      if (truth->stamps.empty()) est.stamps.clear();  // associate by index
      const Evaluation ev = evaluate(*truth, est, options);
      report["eval"] = nlohmann::json::parse(evaluation_json(ev));
      // The front end alone on the same truth: what fusion must never make worse locally.
      Trajectory odometry;
      for (const auto& f : run.odometry) odometry.stamps.push_back(f.stamp), odometry.poses.push_back(f.pose);
      make_relative_to_first(odometry);
      if (truth->stamps.empty()) odometry.stamps.clear();
      options.est_name = (out / "odometry_kitti.txt").string();
      report["eval_odometry"] = nlohmann::json::parse(evaluation_json(evaluate(*truth, odometry, options)));
      // Loops against the truth, when it has a pose per scan (the simulator's does).
      if (truth->poses.size() == run.frames.size()) {
        std::vector<Eigen::Isometry3d> keyframe_truth;
        for (const auto& kf : run.keyframes) keyframe_truth.push_back(truth->poses.at(kf->scan_seq));
        LoopCheckOptions check_options;
        check_options.min_accum_distance = config.loop.min_accum_distance;
        const LoopCheck check = check_loops(keyframe_truth, run.loops, check_options);
        nlohmann::json missed = nlohmann::json::array();
        for (const auto& [a, b] : check.missed) missed.push_back({a, b});
        report["loops_checked"] = {{"correct", check.correct},       {"wrong", check.wrong},
                                   {"revisits", check.revisits},     {"revisits_closed", check.revisits_closed},
                                   {"missed_keyframes", missed},     {"revisit_radius_m", check_options.revisit_radius},
                                   {"max_error_m", check_options.max_error_m}, {"max_error_deg", check_options.max_error_deg}};
      }
      write_eval_plots(ev, out);
      std::cout << evaluation_table(ev);
    }
    if (run.enu && !o->no_eval) {
      if (const auto geo_truth = load_geo_truth(dataset)) {
        std::vector<double> stamps;
        std::vector<Eigen::Isometry3d> poses;
        for (const auto& f : run.frames) stamps.push_back(f.stamp), poses.push_back(f.pose);
        const Eigen::Vector3d lever = dataset.T_lidar_imu.value_or(Eigen::Isometry3d::Identity()).translation();
        const GeorefEvaluation geo = evaluate_georef(*geo_truth, poses, *run.enu, stamps, dataset.gps,
                                                     screen_gps(dataset.gps, config.graph.gps_max_jump), lever);
        report["georef_eval"] = nlohmann::json::parse(georef_evaluation_json(geo));
        std::cout << "georeferenced: RMSE " << geo.rmse_m << " m against the " << geo.truth_kind
                  << " truth (GPS fixes " << geo.gps_rmse_m << " m; their drive mean " << geo.gps_mean_error.norm()
                  << " m; about it " << geo.rmse_about_gps_mean_m << " m)\n";
      }
    }
    for (std::size_t i = 0; i < run.gps_warnings.size() && i < 5; ++i) std::cerr << "warning: " << run.gps_warnings[i] << '\n';
    if (run.gps_warnings.size() > 5)
      std::cerr << "warning: " << run.gps_warnings.size() - 5 << " more GPS warnings (see report.json gps)\n";
    std::ofstream(out / "report.json") << report.dump(2) << '\n';
    std::cout << "run: " << run.frames.size() << " scans, " << run.keyframes.size() << " keyframes, "
              << run.loops.size() << " loops, " << degraded
              << " degraded, " << std::fixed << std::setprecision(2) << report["scans_per_s"].get<double>()
              << " scans/s, peak RSS " << std::setprecision(0) << run.peak_rss_mb << " MB -> " << out.string() << '\n';
  });
}

}  // namespace artslam::cli
