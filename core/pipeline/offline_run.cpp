#include "core/pipeline/offline_run.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>

#include "core/io/io_error.hpp"
#include "core/pipeline/frontend.hpp"
#include "core/util/memory.hpp"

namespace artslam {

Eigen::Isometry3d OfflineRun::T_map_first() const {
  return frames.empty() ? Eigen::Isometry3d::Identity() : frames.front().pose;
}

Trajectory OfflineRun::map_trajectory() const {
  Trajectory t;
  for (const auto& f : frames) t.stamps.push_back(f.stamp), t.poses.push_back(f.pose);
  return t;
}

Trajectory OfflineRun::trajectory() const {
  Trajectory t = map_trajectory();
  make_relative_to_first(t);
  return t;
}

Trajectory OfflineRun::keyframe_trajectory() const {
  Trajectory t;
  const Eigen::Isometry3d first_inv = T_map_first().inverse();
  for (std::size_t i = 0; i < keyframes.size(); ++i)
    t.stamps.push_back(keyframes[i]->stamp), t.poses.push_back(first_inv * keyframe_poses[i]);
  return t;
}

OfflineRun run_offline(const Dataset& dataset, const SlamConfig& config,
                       const std::function<void(std::size_t, std::size_t)>& progress) {
  OfflineRun run;
  const ExecutionMode mode = config.run.threaded ? ExecutionMode::kThreaded : ExecutionMode::kSequential;
  std::mutex mutex;
  std::atomic<std::size_t> done{0};
  const auto begin = std::chrono::steady_clock::now();
  {
    FrontEnd frontend(config, mode);
    auto frames_sub = frontend.frames.subscribe([&](const FramePoseConstPtr& f) {
      std::lock_guard lock(mutex);
      run.frames.push_back(*f);
      ++done;
    });
    auto keyframes_sub = frontend.keyframes.subscribe([&](const KeyframeConstPtr& kf) {
      std::lock_guard lock(mutex);
      run.keyframes.push_back(kf);
    });
    auto floors_sub = frontend.floors.subscribe([&](const FloorCoeffsConstPtr& f) {
      std::lock_guard lock(mutex);
      run.floors.push_back(*f);
    });
    for (std::size_t i = 0; i < dataset.size(); ++i) {
      CloudReadReport report;
      Scan scan;
      try {
        scan = dataset.load_scan(i, &report);
      } catch (const IoError& e) {
        run.unreadable.emplace_back(i, e.what());
        scan = Scan{i, dataset.stamps[i], std::make_shared<const PointCloud>()};
      }
      frontend.push(std::make_shared<const Scan>(std::move(scan)));
      run.dropped_nonfinite += report.dropped_nonfinite;
      if (mode == ExecutionMode::kSequential) frontend.run_until_idle();
      if (progress) progress(done, dataset.size());
    }
    frontend.finish();
    run.stages = frontend.stats();
  }
  // Keyframes carry the floor found in them (the floor stage ran after each keyframe was published).
  std::map<std::uint64_t, const FloorCoeffs*> floor_of;
  for (const auto& f : run.floors) floor_of[f.scan_seq] = &f;
  for (auto& kf : run.keyframes) {
    const auto it = floor_of.find(kf->scan_seq);
    if (kf->floor || it == floor_of.end()) continue;
    auto with_floor = std::make_shared<Keyframe>(*kf);
    with_floor->floor = *it->second;
    kf = with_floor;
  }
  // Back end: loops and the pose graph over the keyframes, then every scan follows its keyframe.
  // GPS fixes are screened first (bad ones never reach the graph) and placed at the IMU/GPS unit, whose offset
  // from the LiDAR the calibration gives.
  BackEnd backend(config, dataset.T_lidar_imu.value_or(Eigen::Isometry3d::Identity()));
  if (config.graph.use_gps && !dataset.gps.empty()) {
    if (!dataset.T_lidar_imu)
      run.gps_warnings.push_back("no IMU/GPS-to-LiDAR calibration: GPS positions taken at the LiDAR itself");
    backend.add_gps(screen_gps(dataset.gps, config.graph.gps_max_jump, &run.gps_screen, &run.gps_warnings));
  }
  backend.add_imu(dataset.imu);
  for (const auto& kf : run.keyframes) backend.add(kf);
  backend.finish();
  run.gps_usage = backend.gps_usage();
  if (run.gps_usage.aligned) run.enu = backend.enu();
  run.loops = backend.loops();
  run.stages.push_back(StageStats{"loop", run.keyframes.size(), 0, 0, backend.loop_ms()});
  run.stages.push_back(StageStats{"graph", backend.graph_ms().size(), 0, 0, backend.graph_ms()});
  std::map<std::uint64_t, Eigen::Isometry3d> correction;  // keyframe id -> optimised · odometry⁻¹
  for (const auto& kf : run.keyframes) {
    run.keyframe_poses.push_back(backend.pose(kf->id));
    correction[kf->id] = run.keyframe_poses.back() * kf->odom.inverse();
  }
  run.odometry = run.frames;
  for (auto& f : run.frames) {
    const auto it = correction.find(f.keyframe_id);
    if (it != correction.end()) f.pose = it->second * f.pose;
  }
  run.processing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  if (progress) progress(dataset.size(), dataset.size());
  // Floor results of parallel workers may arrive out of order.
  std::sort(run.floors.begin(), run.floors.end(), [](const auto& a, const auto& b) { return a.scan_seq < b.scan_seq; });
  run.peak_rss_mb = peak_rss_mb();
  return run;
}

}  // namespace artslam
