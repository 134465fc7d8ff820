#include "tools/sim/simulate.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>

#include "artslam/version.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/trajectory_io.hpp"
#include "tools/sim/gps_model.hpp"
#include "tools/sim/lidar_model.hpp"
#include "tools/sim/town.hpp"
#include "tools/sim/town_svg.hpp"
#include "tools/sim/vehicle_path.hpp"

namespace artslam::sim {

namespace fs = std::filesystem;

namespace {

// Drives start on a fixed date: KITTI raw timestamps are local date-times and only differences matter.
std::string datetime(double seconds) {
  const long whole = static_cast<long>(seconds);
  const long nanos = std::lround((seconds - static_cast<double>(whole)) * 1e9);
  char buf[64];
  std::snprintf(buf, sizeof buf, "2026-06-01 %02ld:%02ld:%02ld.%09ld", 10 + whole / 3600, whole / 60 % 60, whole % 60,
                nanos);
  return buf;
}

std::ofstream create(const fs::path& file, std::ios::openmode mode = std::ios::trunc) {
  std::ofstream out(file, mode);
  if (!out) throw IoError(file, "cannot create file");
  return out;
}

std::string name10(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%010zu", i);
  return buf;
}

void write_oxts(const fs::path& file, const OxtsRecord& r) {
  auto out = create(file);
  out << std::setprecision(14);
  out << r.lat << ' ' << r.lon << ' ' << r.alt << ' ' << r.roll << ' ' << r.pitch << ' ' << r.yaw << ' ' << r.vn << ' '
      << r.ve << ' ' << r.vf << ' ' << r.vl << ' ' << r.vu << ' ' << r.ax << ' ' << r.ay << ' ' << r.az << ' ' << r.af
      << ' ' << r.al << ' ' << r.au << ' ' << r.wx << ' ' << r.wy << ' ' << r.wz << ' ' << r.wf << ' ' << r.wl << ' '
      << r.wu << ' ' << r.pos_accuracy << ' ' << r.vel_accuracy << ' ' << r.navstat << ' ' << r.numsats << ' '
      << r.posmode << ' ' << r.velmode << ' ' << r.orimode << '\n';
}

const char* kDataFormat =
    "lat:   latitude of the oxts-unit (deg)\nlon:   longitude of the oxts-unit (deg)\n"
    "alt:   altitude of the oxts-unit (m)\nroll:  roll angle (rad),    0 = level, positive = left side up\n"
    "pitch: pitch angle (rad),   0 = level, positive = front down\n"
    "yaw:   heading (rad),       0 = east,  positive = counter clockwise\n"
    "vn ve vf vl vu: velocities (m/s)\nax ay az af al au: accelerations (m/s^2)\n"
    "wx wy wz wf wl wu: angular rates (rad/s)\npos_accuracy: position accuracy (north/east in m)\n"
    "vel_accuracy: velocity accuracy (north/east in m/s)\nnavstat numsats posmode velmode orimode\n"
    "(written by artslam sim; layout as KITTI raw oxts/dataformat.txt)\n";

void write_rt(const fs::path& file, const Eigen::Isometry3d& T) {
  auto out = create(file);
  out << std::setprecision(10) << "calib_time: artslam sim\nR:";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out << ' ' << T.linear()(r, c);
  out << "\nT: " << T.translation().x() << ' ' << T.translation().y() << ' ' << T.translation().z() << '\n';
}

}  // namespace

DrivePlan plan_drive(const SimConfig& config) {
  if (config.frames < 2) throw std::invalid_argument("a drive needs at least 2 frames");
  if (!(config.rate_hz > 0)) throw std::invalid_argument("rate_hz must be positive");
  DrivePlan plan;
  const std::size_t n = config.frames;
  const double duration = static_cast<double>(n - 1) / config.rate_hz;
  plan.length_m = config.length_m > 0 ? config.length_m : duration * config.speed_mps;
  plan.town = generate_town(config);
  plan.path = std::make_shared<const VehiclePath>(plan.town.route, plan.length_m, duration,
                                                  plan.town.world->terrain(), config.sensor_height);
  for (std::size_t i = 0; i < n; ++i) {
    plan.times.push_back(static_cast<double>(i) / config.rate_hz);
    plan.poses.push_back(plan.path->lidar_pose(plan.times.back()));
  }
  return plan;
}

SimSummary simulate_drive(const SimConfig& config, const fs::path& dir,
                          const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto begin = std::chrono::steady_clock::now();
  const DrivePlan plan = plan_drive(config);
  const std::size_t n = config.frames;
  const Town& town = plan.town;
  const VehiclePath& path = *plan.path;
  const std::vector<double>& times = plan.times;
  const std::vector<Eigen::Isometry3d>& poses = plan.poses;
  const double length = plan.length_m;
  const EnuFrame enu(config.origin);
  const LidarSpec spec = lidar_spec(config.lidar, config.max_range);
  std::vector<Eigen::Vector2d> path_xy;
  for (const auto& p : poses) path_xy.push_back(p.translation().head<2>());
  // The OXTS packets: one per scan at its stamp, or at imu_rate_hz over the drive and one sweep beyond either end
  // (a rolling sweep's gyro must cover the first and last sweeps).
  std::vector<double> packet_times = times;
  std::vector<Eigen::Isometry3d> packet_poses = poses;
  if (config.imu_rate_hz > 0) {
    packet_times.clear(), packet_poses.clear();
    const double margin = 1.0 / config.rate_hz, end = times.back() + margin;
    for (long j = std::lround(std::floor(-margin * config.imu_rate_hz));; ++j) {
      const double t = static_cast<double>(j) / config.imu_rate_hz;
      if (t > end + 1e-9) break;
      packet_times.push_back(t);
      packet_poses.push_back(path.lidar_pose(t, true));
    }
  }
  GpsTrack gps = simulate_gps(packet_poses, packet_times, config, enu);
  if (!config.gps)  // an INS without its receiver: attitude and rates, no position fix
    for (auto& r : gps.records) r.posmode = 0, r.velmode = 0, r.numsats = 0;

  for (const char* sub : {"velodyne_points/data", "oxts/data", "groundtruth"}) fs::create_directories(dir / sub);
  if (config.rolling_sweep) fs::create_directories(dir / "velodyne_points/point_times");
  // Where in its sweep a scan's stamp lies (the sweep spans [stamp - f·T, stamp + (1 - f)·T]); the truth is the
  // pose at the stamp.
  const double sweep = 1.0 / config.rate_hz;
  const double stamp_at = config.rolling_sweep ? stamp_fraction(config.sweep_stamp) : 0.5;
  {
    auto stamps = create(dir / "velodyne_points/timestamps.txt");
    auto start = create(dir / "velodyne_points/timestamps_start.txt");
    auto end = create(dir / "velodyne_points/timestamps_end.txt");
    auto oxts_stamps = create(dir / "oxts/timestamps.txt");
    const double half_sweep = 0.5 / config.rate_hz;
    for (std::size_t i = 0; i < n; ++i) {
      stamps << datetime(times[i] + 1.0) << '\n';  // +1 s keeps start-of-sweep stamps non-negative
      if (config.rolling_sweep) {
        start << datetime(times[i] + 1.0 - stamp_at * sweep) << '\n';
        end << datetime(times[i] + 1.0 + (1.0 - stamp_at) * sweep) << '\n';
      } else {
        start << datetime(times[i] + 1.0 - half_sweep) << '\n';
        end << datetime(times[i] + 1.0 + half_sweep) << '\n';
      }
    }
    for (std::size_t j = 0; j < packet_times.size(); ++j) {
      oxts_stamps << datetime(packet_times[j] + 1.0) << '\n';
      write_oxts(dir / "oxts/data" / (name10(j) + ".txt"), gps.records[j]);
    }
    create(dir / "oxts/dataformat.txt") << kDataFormat;
  }
  write_rt(dir / "calib_imu_to_velo.txt", lidar_from_imu(config));
  Eigen::Isometry3d velo_to_cam = Eigen::Isometry3d::Identity();  // a forward camera 0.27 m ahead
  velo_to_cam.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  velo_to_cam.translation() << 0.0, -0.08, -0.27;
  write_rt(dir / "calib_velo_to_cam.txt", velo_to_cam);

  Trajectory relative, absolute;
  const Eigen::Isometry3d first_inv = poses[0].inverse();
  for (const auto& p : poses) relative.poses.push_back(first_inv * p), absolute.poses.push_back(p);
  write_kitti_trajectory(dir / "groundtruth/poses_lidar_kitti.txt", relative);
  write_kitti_trajectory(dir / "groundtruth/poses_lidar_enu_kitti.txt", absolute);
  create(dir / "groundtruth/origin.txt") << std::setprecision(12) << config.origin.latitude << ' '
                                         << config.origin.longitude << ' ' << config.origin.altitude << '\n';
  {
    auto err = create(dir / "groundtruth/gps_error.txt");
    err << (config.imu_rate_hz > 0 ? "# packet" : "# frame")
        << " east_m north_m up_m degraded  (reported minus true position of the GPS/IMU unit)\n"
        << std::fixed << std::setprecision(4);
    for (std::size_t i = 0; i < packet_times.size(); ++i)
      err << i << ' ' << gps.error_enu[i].x() << ' ' << gps.error_enu[i].y() << ' ' << gps.error_enu[i].z() << ' '
          << (gps.degraded[i] ? 1 : 0) << '\n';
  }
  create(dir / "groundtruth/sim_config.txt")
      << "version " << kVersion << " (" << kGitRevision << ")\nscenario " << to_string(config.scenario) << "\nframes " << n << "\nrate_hz " << config.rate_hz << "\nseed "
      << config.seed << "\nlidar " << to_string(config.lidar) << "\nlength_m " << length << "\ncruise_speed_mps "
      << path.cruise_speed() << "\nmotion_distortion " << config.motion_distortion << "\nsensor_height "
      << config.sensor_height << '\n';
  if (config.rolling_sweep)
    create(dir / "groundtruth/sim_config.txt", std::ios::app) << "rolling_sweep 1\nsweep_stamp "
                                                               << to_string(config.sweep_stamp) << '\n';
  if (config.imu_rate_hz > 0) create(dir / "groundtruth/sim_config.txt", std::ios::app) << "imu_rate_hz " << config.imu_rate_hz << '\n';
  if (config.town_seed)
    create(dir / "groundtruth/sim_config.txt", std::ios::app)
        << "town_seed " << config.town_seed << "\ntown_block_m " << config.town_block_m << "\nroute_variant "
        << config.route_variant << '\n';
  if (config.scene_seed) create(dir / "groundtruth/sim_config.txt", std::ios::app) << "scene_seed " << config.scene_seed << '\n';
  if (!config.gps) create(dir / "groundtruth/sim_config.txt", std::ios::app) << "gps 0\n";
  write_town_svg(dir / "groundtruth/town.svg", town, path_xy);

  // The scans, frames in parallel; each frame has its own seed so the order does not matter.
  std::atomic<std::size_t> done{0}, points{0};
  std::mutex progress_mutex;
  const std::size_t threads = config.threads ? config.threads : tbb::this_task_arena::max_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    // Column j is taken at (j / steps - stamp_at) · T from the stamp.
    const auto column_time = [&](int column) {
      return (static_cast<double>(column) / spec.azimuth_steps - stamp_at) * sweep;
    };
    const auto column_pose = [&](int column) {
      if (!config.motion_distortion && !config.rolling_sweep) return poses[i];
      return path.lidar_pose(times[i] + column_time(column), config.rolling_sweep);
    };
    const auto cloud = scan(*town.world, spec, config, column_pose, poses[i], config.seed * 1000003ULL + i,
                            config.rolling_sweep ? std::function<double(int)>(column_time) : nullptr);
    write_kitti_bin(dir / "velodyne_points/data" / (name10(i) + ".bin"), *cloud);
    if (config.rolling_sweep) write_point_times(dir / "velodyne_points/point_times" / (name10(i) + ".bin"), *cloud);
    points += cloud->size();
    const std::size_t k = ++done;
    if (progress) {
      std::lock_guard lock(progress_mutex);
      progress(k, n);
    }
  });

  SimSummary summary;
  summary.frames = n;
  summary.points = points;
  summary.length_m = length;
  summary.cruise_speed = path.cruise_speed();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  summary.frames_per_second = static_cast<double>(n) / summary.seconds;
  return summary;
}

}  // namespace artslam::sim
