#include <iostream>
#include <sstream>

#include "tools/cli/commands.hpp"
#include "tools/cli/progress_bar.hpp"
#include "tools/sim/simulate.hpp"

namespace artslam::cli {

namespace {
struct SimOptions {
  std::string scenario = "loop", lidar = "hdl64", sweep_stamp = "start", output, origin;
  sim::SimConfig config;
};

GeoPoint parse_origin(const std::string& text) {
  GeoPoint p;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> p.latitude >> c1 >> p.longitude >> c2 >> p.altitude) || c1 != ',' || c2 != ',' ||
      std::abs(p.latitude) > 90 || std::abs(p.longitude) > 180)
    throw std::invalid_argument("--origin must be 'lat,lon,alt' in degrees and metres, got '" + text + "'");
  return p;
}
}  // namespace

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  auto* cmd = app.add_subcommand("sim", "Simulate a LiDAR + GPS/IMU drive through a procedural town (KITTI raw layout)");
  cmd->add_option("--scenario", o->scenario, "loop | noloop | hills | sparse")->capture_default_str();
  cmd->add_option("--frames", o->config.frames, "Number of scans")->capture_default_str()->check(CLI::Range(2, 1000000));
  cmd->add_option("--length", o->config.length_m, "Route length in metres (0: frames/rate x speed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--speed", o->config.speed_mps, "Mean speed in m/s when --length is not given")
      ->capture_default_str()->check(CLI::Range(0.5, 40.0));
  cmd->add_option("--rate", o->config.rate_hz, "Scan rate in Hz")->capture_default_str()->check(CLI::Range(1.0, 50.0));
  cmd->add_option("--seed", o->config.seed, "Random seed (same seed, same drive)")->capture_default_str();
  cmd->add_option("--town-seed", o->config.town_seed,
                  "A town of its own that several drives share (0: the town follows --seed and the route)")
      ->capture_default_str();
  cmd->add_option("--town-block", o->config.town_block_m, "With --town-seed: block size, m")
      ->capture_default_str()->check(CLI::Range(30.0, 300.0));
  cmd->add_option("--route-variant", o->config.route_variant,
                  "With --town-seed: the loop route mirrored (1 east-west, 2 north-south) and/or reversed (4)")
      ->capture_default_str()->check(CLI::Range(0, 7));
  cmd->add_option("--scene-seed", o->config.scene_seed,
                  "Scene changes: parked cars moved or gone, new objects at the kerbs (0: none)")
      ->capture_default_str();
  cmd->add_flag("!--no-gps", o->config.gps, "No GPS position in the OXTS packets (the INS attitude stays)");
  cmd->add_option("--lidar", o->lidar, "hdl64 | vlp16 | os128")->capture_default_str();
  cmd->add_flag("--motion-distortion", o->config.motion_distortion, "Take each column at its own time in the sweep");
  cmd->add_flag("--rolling-sweep", o->config.rolling_sweep,
                "Motion distortion with each point's time written (velodyne_points/point_times), for deskewing");
  cmd->add_option("--sweep-stamp", o->sweep_stamp, "With --rolling-sweep: the stamp is the sweep's start | middle | end")
      ->capture_default_str();
  cmd->add_option("--imu-rate", o->config.imu_rate_hz, "OXTS (GPS/INS) packets per second (0: one per scan)")
      ->capture_default_str()->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--origin", o->origin, "Geodetic origin 'lat,lon,alt' (default 45.478,9.227,130)");
  cmd->add_option("--gps-white-sigma", o->config.gps_white_sigma, "GPS white noise, m 1-sigma horizontal")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--gps-bias-sigma", o->config.gps_bias_sigma, "GPS Gauss-Markov bias, m 1-sigma")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--gps-bias-tau", o->config.gps_bias_tau, "GPS bias correlation time, s")
      ->capture_default_str()->check(CLI::Range(0.1, 1e6));
  cmd->add_option("--gps-vertical-factor", o->config.gps_vertical_factor, "GPS vertical error over horizontal")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--gps-stated-sigma", o->config.gps_stated_sigma,
                  "GPS accuracy the receiver reports, m (0: its true one; smaller: overconfident)")
      ->capture_default_str()->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("!--no-gps-outage", o->config.gps_outage, "Leave out the stretch of degraded GPS fixes");
  cmd->add_option("--threads", o->config.threads, "Threads (0 = all cores)");
  cmd->add_option("-o,--output", o->output, "Output folder (a KITTI raw drive)")->required();
  cmd->callback([o] {
    o->config.scenario = sim::parse_scenario(o->scenario);
    o->config.lidar = sim::parse_lidar_model(o->lidar);
    o->config.sweep_stamp = sim::parse_sweep_stamp(o->sweep_stamp);
    if (!o->origin.empty()) o->config.origin = parse_origin(o->origin);
    ProgressBar bar("sim", o->config.frames);
    const auto summary = sim::simulate_drive(o->config, o->output, [&](std::size_t d, std::size_t) { bar.update(d); });
    bar.finish();
    std::cout << "simulated " << summary.frames << " frames (" << o->scenario << ", " << o->lidar << ", seed "
              << o->config.seed << "): " << summary.length_m << " m, " << summary.points / summary.frames << " points/scan, "
              << summary.seconds << " s ("
              << summary.frames_per_second << " frames/s) -> " << o->output << '\n';
  });
}

}  // namespace artslam::cli
